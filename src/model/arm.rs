//! Kinematics, muscle paths and the two-link Lagrangian dynamics.
//!
//! The kinematics and dynamics take the segments through [`Limb`], so both
//! plants (the λ model's [`Parameters`] and the Flash model's) share them.

use super::kernels;
use super::params::{JointPath, Muscle, Parameters, Segment, ELBOW, MUSCLE_COUNT, SHOULDER};

/// The arm's two rigid links.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segments {
    pub upper_arm: Segment,
    pub forearm: Segment,
}

/// Anything that carries the arm's segments: each plant's parameters.
pub trait Limb {
    fn segments(&self) -> Segments;
}

impl Limb for Segments {
    fn segments(&self) -> Segments {
        *self
    }
}

impl Limb for Parameters {
    fn segments(&self) -> Segments {
        Segments {
            upper_arm: self.upper_arm,
            forearm: self.forearm,
        }
    }
}

/// Hand position H = E + l2 (cos(q1+q2), sin(q1+q2)).
pub fn hand_position(p: &impl Limb, q: [f64; 2]) -> [f64; 2] {
    let p = &p.segments();
    let (l1, l2) = (p.upper_arm.length, p.forearm.length);
    let s12 = q[0] + q[1];
    [
        l1 * q[0].cos() + l2 * s12.cos(),
        l1 * q[0].sin() + l2 * s12.sin(),
    ]
}

/// Elbow position E = l1 (cos q1, sin q1).
pub fn elbow_position(p: &impl Limb, q: [f64; 2]) -> [f64; 2] {
    let p = &p.segments();
    let l1 = p.upper_arm.length;
    [l1 * q[0].cos(), l1 * q[0].sin()]
}

/// Hand Jacobian ∂H/∂q, row-major: `j[row][col]`, rows x and y.
pub fn jacobian(p: &impl Limb, q: [f64; 2]) -> [[f64; 2]; 2] {
    let p = &p.segments();
    let (l1, l2) = (p.upper_arm.length, p.forearm.length);
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    [
        [-l1 * s1 - l2 * s12, -l2 * s12],
        [l1 * c1 + l2 * c12, l2 * c12],
    ]
}

/// J̇ q̇, the velocity-product part of the hand acceleration (a = J q̈ + J̇ q̇).
pub fn jacobian_dot_qdot(p: &impl Limb, q: [f64; 2], qd: [f64; 2]) -> [f64; 2] {
    let p = &p.segments();
    let (l1, l2) = (p.upper_arm.length, p.forearm.length);
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let w1 = qd[0];
    let w12 = qd[0] + qd[1];
    [
        -l1 * c1 * w1 * w1 - l2 * c12 * w12 * w12,
        -l1 * s1 * w1 * w1 - l2 * s12 * w12 * w12,
    ]
}

/// Inverse kinematics on the flexed-elbow (q2 > 0) branch. `None` when the
/// point is out of reach.
pub fn inverse_kinematics(p: &impl Limb, hand: [f64; 2]) -> Option<[f64; 2]> {
    let p = &p.segments();
    let (l1, l2) = (p.upper_arm.length, p.forearm.length);
    let [x, y] = hand;
    let d2 = x * x + y * y;
    let cos_q2 = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if !(-1.0..=1.0).contains(&cos_q2) || !cos_q2.is_finite() {
        return None;
    }
    let q2 = cos_q2.acos();
    let q1 = y.atan2(x) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    Some([q1, q2])
}

/// sin and cos of the joint angles, worked out once per evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trig {
    pub sin: [f64; 2],
    pub cos: [f64; 2],
    /// sin and cos of q1 + q2.
    pub sin12: f64,
    pub cos12: f64,
}

impl Trig {
    #[inline(always)]
    pub fn new(q: [f64; 2]) -> Trig {
        let ([s1, s2], [c1, c2]) = kernels::sin_cos2(q);
        Trig {
            sin: [s1, s2],
            cos: [c1, c2],
            sin12: s1 * c2 + c1 * s2,
            cos12: c1 * c2 - s1 * s2,
        }
    }
}

/// One joint's path with its constants worked out once.
#[derive(Clone, Copy, Debug, PartialEq)]
enum PathConstants {
    None,
    Pulley {
        radius: f64,
    },
    Straight {
        sum_sq: f64,
        two_ab: f64,
        ab: f64,
        sin_origin: f64,
        cos_origin: f64,
    },
}

impl PathConstants {
    fn new(path: &JointPath) -> PathConstants {
        match *path {
            JointPath::None => PathConstants::None,
            JointPath::Pulley { radius } => PathConstants::Pulley { radius },
            JointPath::Straight {
                origin: a,
                insertion: b,
                origin_angle,
            } => {
                let (so, co) = origin_angle.sin_cos();
                PathConstants::Straight {
                    sum_sq: a * a + b * b,
                    two_ab: 2.0 * a * b,
                    ab: a * b,
                    sin_origin: so,
                    cos_origin: co,
                }
            }
        }
    }

    /// Length contributed at angle q (given its sin and cos) and dl/dq.
    #[inline]
    fn length(&self, q: f64, sin_q: f64, cos_q: f64) -> (f64, f64) {
        match *self {
            PathConstants::None => (0.0, 0.0),
            PathConstants::Pulley { radius } => (radius * q, radius),
            PathConstants::Straight {
                sum_sq,
                two_ab,
                ab,
                sin_origin,
                cos_origin,
            } => {
                // Interior angle φ = origin_angle − q.
                let sin_phi = sin_origin * cos_q - cos_origin * sin_q;
                let cos_phi = cos_origin * cos_q + sin_origin * sin_q;
                let l = (sum_sq - two_ab * cos_phi).sqrt();
                // dl/dq = dl/dφ · dφ/dq = (ab sin φ / l) · (−1)
                (l, -ab * sin_phi / l)
            }
        }
    }
}

/// Muscle length and moment arms at posture `q`. Moment arms are −∂l/∂q by
/// construction (flexors positive, extensors negative).
pub fn muscle_length(p: &Parameters, m: &Muscle, q: [f64; 2]) -> (f64, [f64; 2]) {
    let mut length = m.rest_length;
    let mut arms = [0.0; 2];
    for j in [SHOULDER, ELBOW] {
        let path = PathConstants::new(&m.path[j]);
        let (s, c) = q[j].sin_cos();
        let (l, dl) = path.length(q[j], s, c);
        let r = p.reference_posture[j];
        let (l_ref, _) = path.length(r, r.sin(), r.cos());
        length += l - l_ref;
        arms[j] = -dl;
    }
    (length, arms)
}

/// Lengths (m), lengthening velocities (m/s) and moment arms (m) of all
/// muscles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MuscleKinematics {
    pub length: [f64; MUSCLE_COUNT],
    pub velocity: [f64; MUSCLE_COUNT],
    pub moment_arm: [[f64; 2]; MUSCLE_COUNT],
}

/// The muscle paths with their constants and reference-posture offsets worked
/// out once, for the integrator's inner loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MusclePaths {
    paths: [[PathConstants; 2]; MUSCLE_COUNT],
    /// l(q) = offset + Σ_j path_j(q_j).
    offset: [f64; MUSCLE_COUNT],
    /// The paths again, by joint, in one form for every kind of path.
    lanes: [JointLanes; 2],
}

/// The six muscles' paths at one joint as one formula, so that the
/// integrator's kinematics is a loop without branches the compiler
/// vectorizes: path(q) = radius q + straight √(sum_sq − two_ab cos φ), with
/// dl/dq = radius − ab sin φ / √(…), φ = origin_angle − q. A pulley has
/// straight = 0, ab = 0 and sum_sq = 1 (so the root is 1 and its terms are
/// ±0); a straight path has radius = 0 and straight = 1; no path, all zero
/// but sum_sq = 1. Each length and slope is the one of
/// [`PathConstants::length`] plus an exact zero: the same value (a −0 can
/// come out +0).
#[derive(Clone, Copy, Debug, PartialEq)]
struct JointLanes {
    radius: [f64; MUSCLE_COUNT],
    straight: [f64; MUSCLE_COUNT],
    sum_sq: [f64; MUSCLE_COUNT],
    two_ab: [f64; MUSCLE_COUNT],
    ab: [f64; MUSCLE_COUNT],
    sin_origin: [f64; MUSCLE_COUNT],
    cos_origin: [f64; MUSCLE_COUNT],
}

impl JointLanes {
    fn new(paths: &[[PathConstants; 2]; MUSCLE_COUNT], j: usize) -> JointLanes {
        let mut w = JointLanes {
            radius: [0.0; MUSCLE_COUNT],
            straight: [0.0; MUSCLE_COUNT],
            sum_sq: [1.0; MUSCLE_COUNT],
            two_ab: [0.0; MUSCLE_COUNT],
            ab: [0.0; MUSCLE_COUNT],
            sin_origin: [0.0; MUSCLE_COUNT],
            cos_origin: [0.0; MUSCLE_COUNT],
        };
        for (i, path) in paths.iter().enumerate() {
            match path[j] {
                PathConstants::None => {}
                PathConstants::Pulley { radius } => w.radius[i] = radius,
                PathConstants::Straight {
                    sum_sq,
                    two_ab,
                    ab,
                    sin_origin,
                    cos_origin,
                } => {
                    w.straight[i] = 1.0;
                    w.sum_sq[i] = sum_sq;
                    w.two_ab[i] = two_ab;
                    w.ab[i] = ab;
                    w.sin_origin[i] = sin_origin;
                    w.cos_origin[i] = cos_origin;
                }
            }
        }
        w
    }
}

impl MusclePaths {
    pub fn new(p: &Parameters) -> MusclePaths {
        let mut paths = [[PathConstants::None; 2]; MUSCLE_COUNT];
        let mut offset = [0.0; MUSCLE_COUNT];
        let reference = Trig::new(p.reference_posture);
        for (i, m) in p.muscles.iter().enumerate() {
            offset[i] = m.rest_length;
            for j in [SHOULDER, ELBOW] {
                paths[i][j] = PathConstants::new(&m.path[j]);
                let r = p.reference_posture[j];
                offset[i] -= paths[i][j].length(r, reference.sin[j], reference.cos[j]).0;
            }
        }
        MusclePaths {
            paths,
            offset,
            lanes: [
                JointLanes::new(&paths, SHOULDER),
                JointLanes::new(&paths, ELBOW),
            ],
        }
    }

    pub fn kinematics(&self, q: [f64; 2], qd: [f64; 2]) -> MuscleKinematics {
        self.kinematics_with(&Trig::new(q), q, qd)
    }

    /// The joint angles and velocities that give a muscle `length` and
    /// `velocity` sample, read from a muscle that wraps a pulley at one
    /// joint and crosses no other (its length is linear in that joint's
    /// angle); `None` when a joint has no such muscle. For checking that a
    /// sample is the kinematics of some posture: the other muscles' values
    /// must then follow.
    pub fn posture_of(
        &self,
        length: &[f64; MUSCLE_COUNT],
        velocity: &[f64; MUSCLE_COUNT],
    ) -> Option<([f64; 2], [f64; 2])> {
        let mut q = [0.0; 2];
        let mut qd = [0.0; 2];
        for j in [SHOULDER, ELBOW] {
            let i = (0..MUSCLE_COUNT).find(|&i| {
                matches!(self.paths[i][j], PathConstants::Pulley { .. })
                    && matches!(self.paths[i][1 - j], PathConstants::None)
            })?;
            let PathConstants::Pulley { radius } = self.paths[i][j] else {
                unreachable!("found a pulley");
            };
            q[j] = (length[i] - self.offset[i]) / radius;
            qd[j] = velocity[i] / radius;
        }
        Some((q, qd))
    }

    #[inline(always)]
    pub fn kinematics_with(&self, t: &Trig, q: [f64; 2], qd: [f64; 2]) -> MuscleKinematics {
        let mut part = [[0.0; MUSCLE_COUNT]; 2];
        let mut slope = [[0.0; MUSCLE_COUNT]; 2];
        for j in [SHOULDER, ELBOW] {
            let w = &self.lanes[j];
            let (sin_q, cos_q) = (t.sin[j], t.cos[j]);
            for i in 0..MUSCLE_COUNT {
                // As in PathConstants::length.
                let sin_phi = w.sin_origin[i] * cos_q - w.cos_origin[i] * sin_q;
                let cos_phi = w.cos_origin[i] * cos_q + w.sin_origin[i] * sin_q;
                let l = (w.sum_sq[i] - w.two_ab[i] * cos_phi).sqrt();
                part[j][i] = w.radius[i] * q[j] + w.straight[i] * l;
                slope[j][i] = w.radius[i] + -w.ab[i] * sin_phi / l;
            }
        }
        let mut k = MuscleKinematics::default();
        for i in 0..MUSCLE_COUNT {
            let (ds, de) = (slope[SHOULDER][i], slope[ELBOW][i]);
            k.length[i] = self.offset[i] + part[SHOULDER][i] + part[ELBOW][i];
            k.moment_arm[i] = [-ds, -de];
            k.velocity[i] = ds * qd[SHOULDER] + de * qd[ELBOW];
        }
        k
    }

    /// [`MusclePaths::kinematics_with`] path by path, as it was written
    /// before the lanes (for the test that both agree).
    #[cfg(test)]
    fn kinematics_by_path(&self, t: &Trig, q: [f64; 2], qd: [f64; 2]) -> MuscleKinematics {
        let mut k = MuscleKinematics::default();
        for i in 0..MUSCLE_COUNT {
            let (ls, ds) =
                self.paths[i][SHOULDER].length(q[SHOULDER], t.sin[SHOULDER], t.cos[SHOULDER]);
            let (le, de) = self.paths[i][ELBOW].length(q[ELBOW], t.sin[ELBOW], t.cos[ELBOW]);
            k.length[i] = self.offset[i] + ls + le;
            k.moment_arm[i] = [-ds, -de];
            k.velocity[i] = ds * qd[SHOULDER] + de * qd[ELBOW];
        }
        k
    }
}

pub fn muscle_kinematics(p: &Parameters, q: [f64; 2], qd: [f64; 2]) -> MuscleKinematics {
    MusclePaths::new(p).kinematics(q, qd)
}

/// Joint accelerations from M q̈ + C q̇ = τ + Jᵀ F, with the trigonometry
/// already worked out.
#[inline(always)]
pub fn joint_acceleration_with(
    p: &impl Limb,
    t: &Trig,
    qd: [f64; 2],
    torque: [f64; 2],
    hand_force: [f64; 2],
) -> [f64; 2] {
    let p = &p.segments();
    let c = velocity_torques_with(p, t.sin[1], qd);
    let mut rhs = [torque[0] - c[0], torque[1] - c[1]];
    if hand_force != [0.0, 0.0] {
        let (l1, l2) = (p.upper_arm.length, p.forearm.length);
        let (jx0, jx1) = (-l1 * t.sin[0] - l2 * t.sin12, -l2 * t.sin12);
        let (jy0, jy1) = (l1 * t.cos[0] + l2 * t.cos12, l2 * t.cos12);
        rhs[0] += jx0 * hand_force[0] + jy0 * hand_force[1];
        rhs[1] += jx1 * hand_force[0] + jy1 * hand_force[1];
    }
    solve2(mass_matrix_with(p, t.cos[1]), rhs)
}

/// Mass matrix M(q) (Hollerbach & Flash 1982).
pub fn mass_matrix(p: &impl Limb, q2: f64) -> [[f64; 2]; 2] {
    let p = &p.segments();
    mass_matrix_with(p, q2.cos())
}

/// M(q) from cos q2.
#[inline(always)]
fn mass_matrix_with(p: &Segments, cos_q2: f64) -> [[f64; 2]; 2] {
    let (u, f) = (&p.upper_arm, &p.forearm);
    let (l1, r1, r2) = (u.length, u.com_distance, f.com_distance);
    let m22 = f.inertia + f.mass * r2 * r2;
    let m12 = m22 + f.mass * l1 * r2 * cos_q2;
    let m11 = u.inertia
        + f.inertia
        + u.mass * r1 * r1
        + f.mass * (l1 * l1 + r2 * r2 + 2.0 * l1 * r2 * cos_q2);
    [[m11, m12], [m12, m22]]
}

/// Coriolis and centripetal torques C(q, q̇) q̇ from sin q2.
#[inline(always)]
fn velocity_torques_with(p: &Segments, sin_q2: f64, qd: [f64; 2]) -> [f64; 2] {
    let h = p.forearm.mass * p.upper_arm.length * p.forearm.com_distance * sin_q2;
    [-h * qd[1] * (2.0 * qd[0] + qd[1]), h * qd[0] * qd[0]]
}

/// Kinetic energy ½ q̇ᵀ M q̇.
pub fn kinetic_energy(p: &impl Limb, q: [f64; 2], qd: [f64; 2]) -> f64 {
    let p = &p.segments();
    let m = mass_matrix(p, q[1]);
    0.5 * (m[0][0] * qd[0] * qd[0] + 2.0 * m[0][1] * qd[0] * qd[1] + m[1][1] * qd[1] * qd[1])
}

/// Solves the 2×2 system a x = b.
#[inline(always)]
pub fn solve2(a: [[f64; 2]; 2], b: [f64; 2]) -> [f64; 2] {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        (b[0] * a[1][1] - a[0][1] * b[1]) / det,
        (a[0][0] * b[1] - a[1][0] * b[0]) / det,
    ]
}

/// The hand's position, Jacobian and J̇ q̇ at one posture.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HandKinematics {
    pub position: [f64; 2],
    /// ∂H/∂q, row-major as [`jacobian`].
    pub jacobian: [[f64; 2]; 2],
    /// J̇ q̇ as [`jacobian_dot_qdot`].
    pub jacobian_dot_qdot: [f64; 2],
}

/// [`hand_position`], [`jacobian`] and [`jacobian_dot_qdot`] from the
/// trigonometry an evaluation already worked out (equal up to rounding: the
/// sine and cosine of q1 + q2 come from the sum formulas).
pub fn hand_kinematics_with(p: &Parameters, t: &Trig, qd: [f64; 2]) -> HandKinematics {
    let (l1, l2) = (p.upper_arm.length, p.forearm.length);
    let (s1, c1, s12, c12) = (t.sin[0], t.cos[0], t.sin12, t.cos12);
    let w1 = qd[0];
    let w12 = qd[0] + qd[1];
    HandKinematics {
        position: [l1 * c1 + l2 * c12, l1 * s1 + l2 * s12],
        jacobian: [
            [-l1 * s1 - l2 * s12, -l2 * s12],
            [l1 * c1 + l2 * c12, l2 * c12],
        ],
        jacobian_dot_qdot: [
            -l1 * c1 * w1 * w1 - l2 * c12 * w12 * w12,
            -l1 * s1 * w1 * w1 - l2 * s12 * w12 * w12,
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::JointPath;

    /// The lanes give every muscle's length, velocity and moment arms equal
    /// to the path-by-path formulas, for every kind of path at each joint,
    /// over postures across and beyond the joints' range.
    #[test]
    fn lanes_agree_with_the_paths() {
        let straight = JointPath::Straight {
            origin: 0.23,
            insertion: 0.05,
            origin_angle: 2.0,
        };
        let kinds = [
            JointPath::None,
            JointPath::Pulley { radius: 0.03 },
            straight,
        ];
        let mut p = Parameters::default();
        let mut checked = 0;
        for (n, (s, e)) in kinds
            .iter()
            .flat_map(|s| kinds.iter().map(move |e| (*s, *e)))
            .enumerate()
        {
            p.muscles[n % MUSCLE_COUNT].path = [s, e];
            for paths in [
                MusclePaths::new(&p),
                MusclePaths::new(&Parameters::default()),
            ] {
                for k in 0..200 {
                    let x = k as f64;
                    let q = [-1.5 + 0.0217 * x, -0.3 + 0.0191 * x];
                    let qd = [3.0 * (0.37 * x).sin(), -2.0 * (0.23 * x).cos()];
                    let t = Trig::new(q);
                    let (a, b) = (
                        paths.kinematics_with(&t, q, qd),
                        paths.kinematics_by_path(&t, q, qd),
                    );
                    assert_eq!(a, b, "q = {q:?}, paths {:?}", p.muscles.map(|m| m.path));
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 9 * 2 * 200);
    }
}
