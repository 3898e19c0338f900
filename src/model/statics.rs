//! Static equilibrium: the torques a λ set produces at rest, the λ sets that
//! hold a posture, and the posture a λ set holds.
//!
//! At rest (q̇ = 0, force filters settled) muscle i develops the active force
//! a_i = s_i (exp(c A_i) − 1), s_i = ρ_i f(0), A_i = [l_i − λ_i]⁺, and the
//! torque balance Σ_i r_i (a_i + p_i) = 0 (r_i its moment arms, p_i its
//! passive force) is *linear* in a. So the λ sets that hold a posture are,
//! in developed-force space, the polyhedron {a ≥ 0, R a = −R p}, and a ↦ λ
//! is one-to-one where a_i > 0. A silent muscle (a_i = 0) is a bound that
//! is active, not a vanishing Jacobian row: the solvers below work on that
//! polyhedron with explicit active sets, so muscles may fall silent or wake
//! up at any via point (docs/planner.md, "The static solver").

use super::arm::{self, muscle_kinematics, solve2, MuscleKinematics, MusclePaths};
use super::muscle::{activation, force_velocity, passive_force, steady_force};
use super::params::{Parameters, JOINT_NAMES, MUSCLE_COUNT};

/// Why a static problem has no answer.
#[derive(Clone, Debug, PartialEq)]
pub enum StaticsError {
    /// The posture is out of reach or a quantity is not finite.
    OutOfReach([f64; 2]),
    /// No muscle crossing this joint can develop force (ρ, c or f(0) is
    /// zero or negative for all of them), so nothing can balance it.
    Uncontrollable { joint: usize },
    /// The muscles that can develop force cannot balance the passive
    /// torques (N m) with non-negative forces.
    Unbalanced { passive_torque: [f64; 2] },
    /// The previous (reference) λ set has a value that is not finite.
    NotFinite { reference: [f64; MUSCLE_COUNT] },
    /// The iteration did not converge; the torque residual (N m) of its
    /// last iterate, NaN when the minimisation itself stalled.
    NoConvergence { residual: f64 },
}

impl std::fmt::Display for StaticsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StaticsError::OutOfReach(p) => {
                write!(f, "position ({}, {}) m is out of reach", p[0], p[1])
            }
            StaticsError::Uncontrollable { joint } => write!(
                f,
                "no muscle crossing the {} can develop force (ρ·c·f(0) is not positive for any \
                 of them), so no λ set can hold the posture",
                JOINT_NAMES[*joint]
            ),
            StaticsError::Unbalanced { passive_torque: t } => write!(
                f,
                "the muscles able to develop force cannot balance the passive torques \
                 ({:.4}, {:.4}) N m with non-negative forces",
                t[0], t[1]
            ),
            StaticsError::NotFinite { reference } => {
                write!(f, "the reference λ set {reference:?} is not finite")
            }
            StaticsError::NoConvergence { residual } if residual.is_nan() => write!(
                f,
                "the search for the nearest λ set did not converge (100 steps)"
            ),
            StaticsError::NoConvergence { residual } => {
                write!(
                    f,
                    "static equilibrium did not converge (torque residual {residual:e} N m)"
                )
            }
        }
    }
}

impl std::error::Error for StaticsError {}

/// What the planner keeps smallest from one via point's λ set to the next.
/// Gribble & Ostry (1996) used minimum λ change and report that minimum
/// change of muscle forces and of joint torques gave similar results
/// (docs/planner.md, "Rules", for how the torque rule is read).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MinimumChange {
    /// ½ Σ_i (λ_i − λ'_i)²: the central command itself.
    #[default]
    Lambda,
    /// ½ Σ_i (F_i − F'_i)²: the static muscle forces.
    Force,
    /// ½ Σ_i Σ_j (r_ij F_i − r'_ij F'_i)²: every muscle's torque at every
    /// joint it crosses (the net torques are zero at every equilibrium).
    Torque,
}

impl MinimumChange {
    pub const ALL: [MinimumChange; 3] = [
        MinimumChange::Lambda,
        MinimumChange::Force,
        MinimumChange::Torque,
    ];

    /// The command-line and report name: `lambda`, `force` or `torque`.
    pub fn name(self) -> &'static str {
        match self {
            MinimumChange::Lambda => "lambda",
            MinimumChange::Force => "force",
            MinimumChange::Torque => "torque",
        }
    }

    /// A phrase for reports.
    pub fn description(self) -> &'static str {
        match self {
            MinimumChange::Lambda => "minimum change of λ (Euclidean)",
            MinimumChange::Force => "minimum change of static muscle forces",
            MinimumChange::Torque => "minimum change of each muscle's joint torques",
        }
    }
}

impl std::fmt::Display for MinimumChange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for MinimumChange {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        MinimumChange::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("unknown rule `{s}`: expected lambda, force or torque"))
    }
}

/// Muscle forces at rest (q̇ = 0, filter settled) for λ at posture q.
pub fn forces_at_rest(
    p: &Parameters,
    q: [f64; 2],
    lambda: &[f64; MUSCLE_COUNT],
) -> [f64; MUSCLE_COUNT] {
    forces_from(p, &muscle_kinematics(p, q, [0.0, 0.0]), lambda)
}

/// [`forces_at_rest`] from the muscle kinematics at rest.
fn forces_from(
    p: &Parameters,
    k: &MuscleKinematics,
    lambda: &[f64; MUSCLE_COUNT],
) -> [f64; MUSCLE_COUNT] {
    let mut f = [0.0; MUSCLE_COUNT];
    for i in 0..MUSCLE_COUNT {
        let m = &p.muscles[i];
        let a = activation(&p.law, k.length[i], 0.0, lambda[i]);
        let active = steady_force(&p.law, m, a) * force_velocity(&p.law, 0.0);
        f[i] = (active + passive_force(m, k.length[i])).max(0.0);
    }
    f
}

/// Net muscle torque at rest.
pub fn torque_at_rest(p: &Parameters, q: [f64; 2], lambda: &[f64; MUSCLE_COUNT]) -> [f64; 2] {
    torque_from(p, &muscle_kinematics(p, q, [0.0, 0.0]), lambda)
}

/// [`torque_at_rest`] from the muscle kinematics at rest (worked out once
/// for the forces and the moment arms).
fn torque_from(p: &Parameters, k: &MuscleKinematics, lambda: &[f64; MUSCLE_COUNT]) -> [f64; 2] {
    let f = forces_from(p, k, lambda);
    let mut t = [0.0; 2];
    for (arm, force) in k.moment_arm.iter().zip(f) {
        t[0] += arm[0] * force;
        t[1] += arm[1] * force;
    }
    t
}

/// The uniform co-contraction λ set at q: every muscle's λ is its length minus
/// `cocontraction`. It does not balance in general.
pub fn cocontraction_lambda(
    p: &Parameters,
    q: [f64; 2],
    cocontraction: f64,
) -> [f64; MUSCLE_COUNT] {
    let k = muscle_kinematics(p, q, [0.0, 0.0]);
    k.length.map(|l| l - cocontraction)
}

/// Torque residual below which a λ set counts as holding its posture (N m).
pub const TORQUE_TOLERANCE: f64 = 1e-10;

type Forces = [f64; MUSCLE_COUNT];

/// The static problem at one posture, in developed-force coordinates.
struct Rest {
    length: [f64; MUSCLE_COUNT],
    arm: [[f64; 2]; MUSCLE_COUNT],
    passive: Forces,
    /// s_i = ρ_i f(0): a_i = s_i (exp(c A_i) − 1). Zero for a muscle that
    /// cannot develop force (ρ, c or f(0) not positive).
    scale: Forces,
    c: f64,
    /// The torque the developed forces must supply: −Σ_i r_i p_i (N m).
    demand: [f64; 2],
}

impl Rest {
    fn new(p: &Parameters, q: [f64; 2]) -> Result<Rest, StaticsError> {
        let k = muscle_kinematics(p, q, [0.0, 0.0]);
        let finite = q.iter().all(|x| x.is_finite())
            && k.length.iter().all(|l| l.is_finite())
            && k.moment_arm.iter().flatten().all(|r| r.is_finite());
        if !finite {
            return Err(StaticsError::OutOfReach(arm::hand_position(p, q)));
        }
        let f0 = force_velocity(&p.law, 0.0);
        let c = p.law.c;
        let mut rest = Rest {
            length: k.length,
            arm: k.moment_arm,
            passive: [0.0; MUSCLE_COUNT],
            scale: [0.0; MUSCLE_COUNT],
            c,
            demand: [0.0; 2],
        };
        for (i, m) in p.muscles.iter().enumerate() {
            rest.passive[i] = passive_force(m, k.length[i]);
            let s = m.rho * f0;
            if c > 0.0 && s > 0.0 && s.is_finite() {
                rest.scale[i] = s;
            }
            for j in 0..2 {
                rest.demand[j] -= k.moment_arm[i][j] * rest.passive[i];
            }
        }
        Ok(rest)
    }

    fn can_act(&self, i: usize) -> bool {
        self.scale[i] > 0.0
    }

    /// Activation A (m) that develops force a ≥ 0.
    fn activation_for(&self, i: usize, a: f64) -> f64 {
        (a / self.scale[i]).ln_1p() / self.c
    }

    /// dA/da (m/N).
    fn activation_slope(&self, i: usize, a: f64) -> f64 {
        1.0 / (self.c * (self.scale[i] + a))
    }

    /// The λ set that develops `a`. A silent muscle's λ is not fixed by its
    /// force; it gets the value nearest to `reference` that keeps it silent.
    fn lambda_for(&self, a: &Forces, reference: &[f64; MUSCLE_COUNT]) -> [f64; MUSCLE_COUNT] {
        let mut l = [0.0; MUSCLE_COUNT];
        for i in 0..MUSCLE_COUNT {
            l[i] = if !self.can_act(i) {
                reference[i]
            } else if a[i] > 0.0 {
                self.length[i] - self.activation_for(i, a[i])
            } else {
                reference[i].max(self.length[i])
            };
        }
        l
    }

    /// Why no non-negative developed forces balance the posture.
    fn infeasible(&self) -> StaticsError {
        for joint in 0..2 {
            if (0..MUSCLE_COUNT).all(|i| !self.can_act(i) || self.arm[i][joint] == 0.0) {
                return StaticsError::Uncontrollable { joint };
            }
        }
        StaticsError::Unbalanced {
            passive_torque: [-self.demand[0], -self.demand[1]],
        }
    }
}

/// ν = M⁺ g for a symmetric positive semi-definite 2×2 M (the pseudo-inverse,
/// so that supports whose moment arms span one direction only still work).
fn pseudo_solve(m: [[f64; 2]; 2], g: [f64; 2]) -> [f64; 2] {
    let half_trace = 0.5 * (m[0][0] + m[1][1]);
    let spread = (0.25 * (m[0][0] - m[1][1]).powi(2) + m[0][1] * m[0][1]).sqrt();
    let (big, small) = (half_trace + spread, half_trace - spread);
    if big <= 0.0 {
        return [0.0; 2];
    }
    if small > 1e-12 * big {
        return solve2(m, g);
    }
    // Rank one: M ≈ big · v vᵀ with v the leading eigenvector.
    let v = if (m[0][0] - small).abs() >= (m[1][1] - small).abs() {
        [m[0][0] - small, m[0][1]]
    } else {
        [m[0][1], m[1][1] - small]
    };
    let n = v[0].hypot(v[1]);
    let v = [v[0] / n, v[1] / n];
    let k = (v[0] * g[0] + v[1] * g[1]) / big;
    [k * v[0], k * v[1]]
}

/// The weighted projection of `target` onto the equilibrium polyhedron:
/// min Σ_i ½ w_i (a_i − t_i)² subject to Σ_i a_i r_i = b, a ≥ 0, and a_i = 0
/// where `free[i]` is false.
///
/// A strictly convex QP. Its minimiser is also the minimiser of the
/// equality-constrained problem on its own support S = {i : a_i > 0}, and
/// every support's equality-constrained minimiser that satisfies a ≥ 0 is a
/// feasible point. So trying every support (at most 2⁶ = 64, each a 2×2
/// solve) and keeping the feasible one of least cost is an exact, finite
/// active-set search: no iteration, no optimality tolerance, and silent
/// muscles are bounds, not singular Jacobian rows. `None` when no support
/// is feasible (the muscles cannot balance the posture).
fn project(
    w: &Forces,
    target: &Forces,
    arm: &[[f64; 2]; MUSCLE_COUNT],
    b: [f64; 2],
    free: [bool; MUSCLE_COUNT],
) -> Option<Forces> {
    let scale = (0..MUSCLE_COUNT)
        .filter(|&i| free[i])
        .map(|i| target[i].abs() * arm[i][0].abs().max(arm[i][1].abs()))
        .fold(b[0].abs().max(b[1].abs()), f64::max)
        .max(f64::MIN_POSITIVE);
    let mut best: Option<(f64, Forces)> = None;
    for support in 0u32..(1 << MUSCLE_COUNT) {
        let inside = |i: usize| support & (1 << i) != 0;
        if (0..MUSCLE_COUNT).any(|i| inside(i) && !free[i]) {
            continue;
        }
        // a_S = t_S − W⁻¹ R_Sᵀ ν with R_S a_S = b: (R_S W⁻¹ R_Sᵀ) ν = R_S t_S − b.
        let mut m = [[0.0; 2]; 2];
        let mut g = [-b[0], -b[1]];
        for i in (0..MUSCLE_COUNT).filter(|&i| inside(i)) {
            let r = arm[i];
            for row in 0..2 {
                g[row] += r[row] * target[i];
                for col in 0..2 {
                    m[row][col] += r[row] * r[col] / w[i];
                }
            }
        }
        let nu = pseudo_solve(m, g);
        let mut a = [0.0; MUSCLE_COUNT];
        let mut feasible = true;
        for i in (0..MUSCLE_COUNT).filter(|&i| inside(i)) {
            a[i] = target[i] - (arm[i][0] * nu[0] + arm[i][1] * nu[1]) / w[i];
            if a[i] < 0.0 {
                // Rounding below zero means the support without i gives the same point.
                if a[i] < -1e-13 * scale {
                    feasible = false;
                }
                a[i] = 0.0;
            }
        }
        if !feasible {
            continue;
        }
        let mut residual = [-b[0], -b[1]];
        for i in 0..MUSCLE_COUNT {
            residual[0] += arm[i][0] * a[i];
            residual[1] += arm[i][1] * a[i];
        }
        if residual[0].abs().max(residual[1].abs()) > 1e-11 * scale {
            continue; // the support's moment arms cannot make b
        }
        let cost: f64 = (0..MUSCLE_COUNT)
            .filter(|&i| free[i])
            .map(|i| 0.5 * w[i] * (a[i] - target[i]).powi(2))
            .sum();
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, a));
        }
    }
    best.map(|(_, a)| a)
}

/// Checks that a λ set holds q, recomputing the torque from scratch: the
/// residual must be below [`TORQUE_TOLERANCE`], or, at co-contractions
/// whose forces make that smaller than rounding, below 64 ulp of the sum of
/// the torque terms |r_ij F_i|.
fn checked(
    p: &Parameters,
    q: [f64; 2],
    lambda: [f64; MUSCLE_COUNT],
) -> Result<[f64; MUSCLE_COUNT], StaticsError> {
    let t = torque_at_rest(p, q, &lambda);
    let residual = t[0].abs().max(t[1].abs());
    let arms = muscle_kinematics(p, q, [0.0, 0.0]).moment_arm;
    let terms: f64 = forces_at_rest(p, q, &lambda)
        .iter()
        .zip(arms)
        .map(|(f, r)| f * (r[0].abs() + r[1].abs()))
        .sum();
    let tolerance = TORQUE_TOLERANCE.max(64.0 * f64::EPSILON * terms);
    if residual < tolerance && lambda.iter().all(|l| l.is_finite()) {
        Ok(lambda)
    } else {
        Err(StaticsError::NoConvergence { residual })
    }
}

/// Minimum λ change with the muscles outside `free` held silent: minimises
/// Φ(a) = Σ_free ½ (A_i(a_i) − d_i)², d_i = l_i − λr_i, over the polyhedron
/// by sequential quadratic programming: each step minimises the Newton model
/// of Φ over the polyhedron exactly ([`project`]), then backtracks along the
/// (feasible) segment until Φ decreases enough. Φ is convex wherever
/// A_i − d_i < 1/c (9 mm at the paper's c), which covers every step between
/// neighbouring via points; outside that the model falls back to the
/// Gauss–Newton curvature. Returns (Φ, a) at convergence.
fn nearest_lambda_on(
    rest: &Rest,
    d: &[f64; MUSCLE_COUNT],
    free: [bool; MUSCLE_COUNT],
) -> Result<(f64, Forces), StaticsError> {
    let phi = |a: &Forces| -> f64 {
        (0..MUSCLE_COUNT)
            .filter(|&i| free[i])
            .map(|i| 0.5 * (rest.activation_for(i, a[i]) - d[i]).powi(2))
            .sum()
    };
    // Start: the forces λr itself would develop here, projected with the
    // Gauss–Newton metric (a linearisation of Φ about them).
    let mut natural = [0.0; MUSCLE_COUNT];
    let mut w = [1.0; MUSCLE_COUNT];
    for i in (0..MUSCLE_COUNT).filter(|&i| free[i]) {
        natural[i] = rest.scale[i] * (rest.c * d[i].max(0.0)).exp_m1();
        w[i] = rest.activation_slope(i, natural[i]).powi(2);
    }
    let mut a = project(&w, &natural, &rest.arm, rest.demand, free).ok_or(rest.infeasible())?;
    let mut value = phi(&a);
    let mut last_moved = f64::INFINITY;
    for _ in 0..100 {
        let mut grad = [0.0; MUSCLE_COUNT];
        let mut hess = [1.0; MUSCLE_COUNT];
        let mut target = a;
        for i in (0..MUSCLE_COUNT).filter(|&i| free[i]) {
            let slope = rest.activation_slope(i, a[i]);
            let excess = rest.activation_for(i, a[i]) - d[i];
            grad[i] = excess * slope;
            // Φ_i'' = A'² (1 − c (A − d)); Gauss–Newton A'² where that is small.
            let gauss_newton = slope * slope;
            hess[i] = (gauss_newton * (1.0 - rest.c * excess)).max(0.1 * gauss_newton);
            target[i] = a[i] - grad[i] / hess[i];
        }
        let next =
            project(&hess, &target, &rest.arm, rest.demand, free).ok_or(rest.infeasible())?;
        let step: Forces = std::array::from_fn(|i| next[i] - a[i]);
        // The largest change of activation (≈ of λ) the step makes (m).
        let moved = (0..MUSCLE_COUNT)
            .filter(|&i| free[i])
            .map(|i| step[i].abs() * rest.activation_slope(i, a[i].min(next[i])))
            .fold(0.0, f64::max);
        if moved <= 1e-9 {
            // Newton's region: take the full step. Near 1e-15 m Φ no longer
            // resolves the change, so stop there, or when rounding stops the
            // steps from shrinking.
            let done = moved <= 1e-15 || (moved <= 1e-12 && moved >= 0.5 * last_moved);
            a = next;
            value = phi(&a);
            if done {
                return Ok((value, a));
            }
            last_moved = moved;
            continue;
        }
        last_moved = moved;
        let slope: f64 = (0..MUSCLE_COUNT).map(|i| grad[i] * step[i]).sum();
        let mut t = 1.0;
        loop {
            let trial: Forces = std::array::from_fn(|i| (a[i] + t * step[i]).max(0.0));
            let v = phi(&trial);
            if v <= value + 1e-4 * t * slope {
                a = trial;
                value = v;
                break;
            }
            t *= 0.5;
            if t < 1e-12 {
                return Err(StaticsError::NoConvergence { residual: f64::NAN });
            }
        }
    }
    Err(StaticsError::NoConvergence { residual: f64::NAN })
}

/// The λ set that holds posture q at rest (zero net torque) and is nearest in
/// Euclidean λ distance to `reference`: min ½‖λ − λr‖² subject to τ(q, λ) = 0.
///
/// A muscle silent under λr at q (λr_i > l_i) can stay silent at no cost or
/// wake up at a cost of at least ½ (λr_i − l_i)²; every such choice (2^k for
/// k silent muscles, k ≤ 6) is solved ([`nearest_lambda_on`]) and the
/// nearest kept, so the result is the nearest set, not only a nearby one.
pub fn nearest_equilibrium_lambda(
    p: &Parameters,
    q: [f64; 2],
    reference: &[f64; MUSCLE_COUNT],
) -> Result<[f64; MUSCLE_COUNT], StaticsError> {
    if !reference.iter().all(|l| l.is_finite()) {
        return Err(StaticsError::NotFinite {
            reference: *reference,
        });
    }
    let rest = Rest::new(p, q)?;
    let d: [f64; MUSCLE_COUNT] = std::array::from_fn(|i| rest.length[i] - reference[i]);
    let silent: Vec<usize> = (0..MUSCLE_COUNT)
        .filter(|&i| rest.can_act(i) && d[i] < 0.0)
        .collect();
    let mut best: Option<(f64, Forces)> = None;
    let mut last_error = None;
    for woken in 0u32..(1 << silent.len()) {
        let mut free: [bool; MUSCLE_COUNT] = std::array::from_fn(|i| rest.can_act(i));
        for (k, &i) in silent.iter().enumerate() {
            free[i] = woken & (1 << k) != 0;
        }
        match nearest_lambda_on(&rest, &d, free) {
            Ok((cost, a)) => {
                if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                    best = Some((cost, a));
                }
            }
            Err(e) => last_error = Some(e),
        }
    }
    match best {
        Some((_, a)) => checked(p, q, rest.lambda_for(&a, reference)),
        None => Err(last_error.unwrap_or_else(|| rest.infeasible())),
    }
}

/// The λ set at posture q chosen by `rule` after the set `previous` held
/// `previous_posture`: the equilibrium set that minimises the rule's
/// objective (see [`MinimumChange`]). For the force and torque rules the
/// objective is a convex quadratic in the developed forces, so the answer
/// is its exact global minimiser ([`project`]); a muscle left silent gets
/// the λ nearest to its previous one that keeps it silent.
pub fn next_equilibrium(
    p: &Parameters,
    q: [f64; 2],
    rule: MinimumChange,
    previous_posture: [f64; 2],
    previous: &[f64; MUSCLE_COUNT],
) -> Result<[f64; MUSCLE_COUNT], StaticsError> {
    if rule == MinimumChange::Lambda {
        return nearest_equilibrium_lambda(p, q, previous);
    }
    if !previous.iter().all(|l| l.is_finite()) {
        return Err(StaticsError::NotFinite {
            reference: *previous,
        });
    }
    let rest = Rest::new(p, q)?;
    let before = Rest::new(p, previous_posture)?;
    let forces = forces_at_rest(p, previous_posture, previous);
    let free: [bool; MUSCLE_COUNT] = std::array::from_fn(|i| rest.can_act(i));
    let mut w = [1.0; MUSCLE_COUNT];
    let mut target = [0.0; MUSCLE_COUNT];
    for i in 0..MUSCLE_COUNT {
        let wanted_force = match rule {
            MinimumChange::Force => forces[i],
            _ => {
                // Σ_j (r_ij F − r'_ij F')² = w (F − Σ_j r_ij r'_ij F' / w)² + const.
                let (r, r0) = (rest.arm[i], before.arm[i]);
                w[i] = r[0] * r[0] + r[1] * r[1];
                if w[i] == 0.0 {
                    w[i] = 1.0;
                    forces[i]
                } else {
                    (r[0] * r0[0] + r[1] * r0[1]) * forces[i] / w[i]
                }
            }
        };
        target[i] = wanted_force - rest.passive[i];
    }
    let a = project(&w, &target, &rest.arm, rest.demand, free).ok_or(rest.infeasible())?;
    checked(p, q, rest.lambda_for(&a, previous))
}

/// The λ set that holds q with the co-contraction of the parameters: the
/// equilibrium set nearest to the uniform co-contraction set.
pub fn equilibrium_lambda(
    p: &Parameters,
    q: [f64; 2],
) -> Result<[f64; MUSCLE_COUNT], StaticsError> {
    nearest_equilibrium_lambda(p, q, &cocontraction_lambda(p, q, p.cocontraction))
}

/// Joint stiffness −∂τ/∂q at rest (N m/rad), by central differences.
pub fn joint_stiffness(p: &Parameters, q: [f64; 2], lambda: &[f64; MUSCLE_COUNT]) -> [[f64; 2]; 2] {
    central_jacobian(|q| torque_at_rest(p, q, lambda), q, 1e-6).map(|row| row.map(|d| -d))
}

/// ∂f/∂q of a torque-like function by central differences with step `h`.
fn central_jacobian(f: impl Fn([f64; 2]) -> [f64; 2], q: [f64; 2], h: f64) -> [[f64; 2]; 2] {
    let mut jac = [[0.0; 2]; 2];
    for c in 0..2 {
        let mut qp = q;
        let mut qm = q;
        qp[c] += h;
        qm[c] -= h;
        let (tp, tm) = (f(qp), f(qm));
        for row in 0..2 {
            jac[row][c] = (tp[row] - tm[row]) / (2.0 * h);
        }
    }
    jac
}

/// The posture at which λ (and a constant hand force) is in static
/// equilibrium, by Newton's method from `guess`.
pub fn equilibrium_posture(
    p: &Parameters,
    lambda: &[f64; MUSCLE_COUNT],
    hand_force: [f64; 2],
    guess: [f64; 2],
) -> Result<[f64; 2], StaticsError> {
    EquilibriumSolver::new(p, false).solve(lambda, hand_force, guess)
}

/// Static equilibria of one set of parameters, one after another: the
/// muscle paths are worked out once, and with `keep_jacobian` the Newton
/// iteration keeps the last Jacobian of the torque (a chord iteration),
/// working out a new one only when an iteration does not reduce the
/// residual tenfold. Along a slowly changing λ (an equilibrium path sampled
/// every millisecond) the kept one serves for many postures; the residual
/// bound is the same.
pub struct EquilibriumSolver<'a> {
    p: &'a Parameters,
    paths: MusclePaths,
    keep_jacobian: bool,
    jacobian: Option<[[f64; 2]; 2]>,
}

impl<'a> EquilibriumSolver<'a> {
    pub fn new(p: &'a Parameters, keep_jacobian: bool) -> EquilibriumSolver<'a> {
        EquilibriumSolver {
            p,
            paths: MusclePaths::new(p),
            keep_jacobian,
            jacobian: None,
        }
    }

    /// The posture at which λ and the hand force are in static equilibrium,
    /// from `guess`.
    pub fn solve(
        &mut self,
        lambda: &[f64; MUSCLE_COUNT],
        hand_force: [f64; 2],
        guess: [f64; 2],
    ) -> Result<[f64; 2], StaticsError> {
        let (p, paths) = (self.p, &self.paths);
        let net = |q: [f64; 2]| {
            let t = torque_from(p, &paths.kinematics(q, [0.0, 0.0]), lambda);
            let j = arm::jacobian(p, q);
            [
                t[0] + j[0][0] * hand_force[0] + j[1][0] * hand_force[1],
                t[1] + j[0][1] * hand_force[0] + j[1][1] * hand_force[1],
            ]
        };
        let mut q = guess;
        let mut r = net(q);
        let mut slow = false;
        for _ in 0..100 {
            let norm = r[0].abs().max(r[1].abs());
            if norm < TORQUE_TOLERANCE {
                return Ok(q);
            }
            let jac = match self.jacobian {
                Some(j) if self.keep_jacobian && !slow => j,
                _ => central_jacobian(net, q, 1e-7),
            };
            self.jacobian = Some(jac);
            let dq = solve2(jac, [-r[0], -r[1]]);
            let mut step = 1.0;
            loop {
                let cand = [q[0] + step * dq[0], q[1] + step * dq[1]];
                let rc = net(cand);
                if rc[0].abs().max(rc[1].abs()) < norm || step < 1e-6 {
                    q = cand;
                    r = rc;
                    break;
                }
                step *= 0.5;
            }
            slow = r[0].abs().max(r[1].abs()) > 0.1 * norm;
        }
        Err(StaticsError::NoConvergence {
            residual: r[0].abs().max(r[1].abs()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (no dev-dependency for one test).
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The projection satisfies the KKT conditions of its QP, checked
    /// independently: feasibility, stationarity on the support with
    /// multipliers from a least-squares fit, and non-negative bound
    /// multipliers off it (which, the QP being convex, make it the minimum).
    #[test]
    fn the_projection_meets_the_kkt_conditions() {
        let mut seed = 7;
        let mut bound_active = 0;
        for case in 0..2000 {
            let mut arm = [[0.0; 2]; MUSCLE_COUNT];
            let mut w = [0.0; MUSCLE_COUNT];
            let mut t = [0.0; MUSCLE_COUNT];
            for i in 0..MUSCLE_COUNT {
                // The arm's sign pattern: flexor/extensor pairs and two-joint muscles.
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                let r = 0.02 + 0.02 * uniform(&mut seed);
                arm[i] = match i {
                    0 | 1 => [sign * r, 0.0],
                    2 | 3 => [0.0, sign * r],
                    _ => [sign * r, sign * (0.02 + 0.02 * uniform(&mut seed))],
                };
                w[i] = 0.1 + uniform(&mut seed);
                t[i] = 60.0 * uniform(&mut seed) - 20.0;
            }
            let b = [uniform(&mut seed) - 0.5, uniform(&mut seed) - 0.5];
            let a = project(&w, &t, &arm, b, [true; MUSCLE_COUNT]).expect("feasible");
            let mut res = [-b[0], -b[1]];
            for i in 0..MUSCLE_COUNT {
                assert!(a[i] >= 0.0, "case {case}: a{i} = {}", a[i]);
                res[0] += arm[i][0] * a[i];
                res[1] += arm[i][1] * a[i];
            }
            assert!(
                res[0].abs().max(res[1].abs()) < 1e-12,
                "case {case}: {res:?}"
            );
            // Stationarity: w (a − t) + R ν − μ = 0, μ = 0 on the support.
            let support: Vec<usize> = (0..MUSCLE_COUNT).filter(|&i| a[i] > 0.0).collect();
            let (mut m, mut g) = ([[0.0; 2]; 2], [0.0; 2]);
            for &i in &support {
                let resid = -w[i] * (a[i] - t[i]);
                for r in 0..2 {
                    g[r] += arm[i][r] * resid;
                    for c in 0..2 {
                        m[r][c] += arm[i][r] * arm[i][c];
                    }
                }
            }
            let nu = pseudo_solve(m, g);
            for i in 0..MUSCLE_COUNT {
                let gap = w[i] * (a[i] - t[i]) + arm[i][0] * nu[0] + arm[i][1] * nu[1];
                if a[i] > 0.0 {
                    assert!(gap.abs() < 1e-9, "case {case}: stationarity {gap} at {i}");
                } else {
                    bound_active += 1;
                    assert!(gap > -1e-9, "case {case}: bound multiplier {gap} at {i}");
                }
            }
        }
        assert!(bound_active > 1000, "the cases exercise the bounds");
    }

    #[test]
    fn rank_deficient_supports_are_solved_by_the_pseudo_inverse() {
        // Only shoulder muscles: the elbow row is zero, b has no elbow part.
        let m = [[2.0, 0.0], [0.0, 0.0]];
        assert_eq!(pseudo_solve(m, [4.0, 0.0]), [2.0, 0.0]);
        let v = pseudo_solve([[1.0, 1.0], [1.0, 1.0]], [2.0, 2.0]);
        assert!((v[0] - 1.0).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15);
        assert_eq!(pseudo_solve([[0.0; 2]; 2], [1.0, 1.0]), [0.0, 0.0]);
    }

    #[test]
    fn muscles_that_cannot_develop_force_are_reported() {
        // Elbow extended past the reference posture: the flexors are
        // stretched, so their passive force must be balanced by extensors.
        let mut p = Parameters::default();
        let q = [45f64.to_radians(), 50f64.to_radians()];
        assert!(equilibrium_lambda(&p, q).is_ok());
        for i in [1, 3, 5] {
            p.muscles[i].rho = 0.0; // no extensor can develop force
        }
        match equilibrium_lambda(&p, q) {
            Err(StaticsError::Unbalanced { passive_torque }) => {
                assert!(passive_torque[1] > 0.0, "{passive_torque:?}")
            }
            other => panic!("{other:?}"),
        }
        p.law.c = 0.0; // no muscle at all
        let e = equilibrium_lambda(&p, q).unwrap_err();
        assert_eq!(e, StaticsError::Uncontrollable { joint: 0 });
        assert!(e
            .to_string()
            .contains("crossing the shoulder can develop force"));
    }

    #[test]
    fn a_reference_set_that_is_not_finite_is_named() {
        let p = Parameters::default();
        let q = p.initial_angles;
        let mut bad = equilibrium_lambda(&p, q).unwrap();
        bad[2] = f64::NAN;
        for rule in MinimumChange::ALL {
            let e = next_equilibrium(&p, q, rule, q, &bad).unwrap_err();
            assert!(matches!(e, StaticsError::NotFinite { .. }), "{rule}: {e:?}");
            assert!(e.to_string().contains("is not finite"));
        }
    }
}
