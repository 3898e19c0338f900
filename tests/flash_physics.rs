//! The Flash (1987) stiffness arm (`lambda_arm::model::flash`) against
//! closed forms: no torque on the equilibrium trajectory, a held equilibrium
//! that does not drift, the small-displacement response of the linearised
//! arm M q̈ + B q̇ + K q = 0 (its undamped modes, and the damped response by
//! the matrix exponential), energy conserved without stiffness and
//! viscosity, the static balance of an external hand force, exact state
//! round trips and a converged default step.

mod flash_support;

use flash_support::ellipse_inputs;
use lambda_arm::model::arm::{self, Trig};
use lambda_arm::model::flash::{joint_torque, Inputs, Parameters, Simulator};
use lambda_arm::model::Undo;
use nalgebra::{Matrix2, Matrix4, Vector4};

fn q0() -> [f64; 2] {
    Parameters::default().initial_angles
}

#[test]
fn on_the_equilibrium_trajectory_the_torque_is_zero() {
    let p = Parameters::default();
    for (q, qd) in [
        ([0.3, 1.2], [0.0, 0.0]),
        ([0.9, 1.9], [1.5, -2.0]),
        ([-0.2, 0.6], [-0.7, 0.4]),
    ] {
        let u = Inputs {
            angle: q,
            velocity: qd,
            hand_force: [0.0; 2],
        };
        assert_eq!(joint_torque(&p, &u, q, qd), [0.0, 0.0]);
    }
    // Off it: K Δq + B Δq̇, entry by entry.
    let u = Inputs {
        angle: [1.0, 2.0],
        velocity: [0.5, -0.5],
        hand_force: [0.0; 2],
    };
    let t = joint_torque(&p, &u, [0.9, 2.2], [0.0, 0.0]);
    let (k, b) = (p.stiffness, p.viscosity);
    let want = [
        k[0][0] * 0.1 + k[0][1] * -0.2 + b[0][0] * 0.5 + b[0][1] * -0.5,
        k[1][0] * 0.1 + k[1][1] * -0.2 + b[1][0] * 0.5 + b[1][1] * -0.5,
    ];
    assert!((t[0] - want[0]).abs() < 1e-12 && (t[1] - want[1]).abs() < 1e-12);
}

#[test]
fn a_held_equilibrium_does_not_drift() {
    let p = Parameters::default();
    let mut sim = Simulator::new(&p, &Inputs::at_rest(q0()), 0.0).unwrap();
    sim.advance(10.0).unwrap();
    assert_eq!(sim.state().q, q0());
    assert_eq!(sim.state().qd, [0.0, 0.0]);
    let o = sim.outputs();
    assert_eq!(o.torque, [0.0, 0.0]);
    assert_eq!(o.angular_acceleration, [0.0, 0.0]);
    assert_eq!(sim.time(), 10.0);
}

fn matrix(m: [[f64; 2]; 2]) -> Matrix2<f64> {
    Matrix2::new(m[0][0], m[0][1], m[1][0], m[1][1])
}

/// x(t) of the linearised arm about q0: ẋ = A x, x = (δq, δq̇),
/// A = [[0, I], [−M⁻¹K, −M⁻¹B]], M = M(q0).
fn linear_response(p: &Parameters, x0: Vector4<f64>, t: f64) -> Vector4<f64> {
    let minv = matrix(arm::mass_matrix(p, q0()[1])).try_inverse().unwrap();
    let (mk, mb) = (-minv * matrix(p.stiffness), -minv * matrix(p.viscosity));
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        mk[(0, 0)], mk[(0, 1)], mb[(0, 0)], mb[(0, 1)],
        mk[(1, 0)], mk[(1, 1)], mb[(1, 0)], mb[(1, 1)],
    );
    (a * t).exp() * x0
}

/// Runs the arm released from q0 + δ (q_eq = q0, at rest) and returns the
/// largest |δq(t) − δq_linear(t)| over `duration` s sampled every 10 ms,
/// and the largest |δq| itself.
fn free_response(p: &Parameters, delta: [f64; 2], duration: f64) -> (f64, f64) {
    let mut start = *p;
    start.initial_angles = [q0()[0] + delta[0], q0()[1] + delta[1]];
    let mut sim = Simulator::new(&start, &Inputs::at_rest(q0()), 0.0).unwrap();
    let x0 = Vector4::new(delta[0], delta[1], 0.0, 0.0);
    let (mut worst, mut size) = (0.0_f64, 0.0_f64);
    for n in 1..=(duration / 0.01).round() as usize {
        sim.advance(0.01).unwrap();
        let lin = linear_response(p, x0, n as f64 * 0.01);
        for j in 0..2 {
            let dq = sim.state().q[j] - q0()[j];
            worst = worst.max((dq - lin[j]).abs());
            size = size.max(dq.abs());
        }
    }
    (worst, size)
}

/// Released 1e-4 rad off its equilibrium, the arm follows the linearised
/// M q̈ + B q̇ + K q = 0: the difference is second order in the displacement
/// (measured 8.6e-10 rad, five orders below it), and with ten times the
/// displacement it grows a hundredfold (it is the nonlinearity, not the
/// integrator).
#[test]
fn a_small_displacement_follows_the_linearised_arm() {
    let p = Parameters::default();
    let (err, size) = free_response(&p, [1e-4, -1e-4], 3.0);
    let (err10, _) = free_response(&p, [1e-3, -1e-3], 3.0);
    eprintln!("free response: |δq| up to {size:.2e} rad, off the linear arm by {err:.2e} (×10 displacement: {err10:.2e})");
    assert!(size > 5e-5, "the arm barely moved: {size}");
    assert!(err < 1e-4 * size, "{err} vs {size}");
    let ratio = err10 / err;
    assert!(
        (50.0..200.0).contains(&ratio),
        "nonlinear error grew ×{ratio}"
    );
}

/// Without viscosity the linearised arm has two undamped modes,
/// det(K − ω² M) = 0; started along a mode shape v (K v = ω² M v) it moves
/// as v cos ωt. Checked for both modes over three periods of each.
#[test]
fn without_viscosity_the_modes_are_those_of_k_and_m() {
    let p = Parameters {
        viscosity: [[0.0; 2]; 2],
        ..Parameters::default()
    };
    let m = arm::mass_matrix(&p, q0()[1]);
    let k = p.stiffness;
    // det(K − λM) = a λ² + b λ + c.
    let a = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let b = -(k[0][0] * m[1][1] + k[1][1] * m[0][0] - k[0][1] * m[1][0] - k[1][0] * m[0][1]);
    let c = k[0][0] * k[1][1] - k[0][1] * k[1][0];
    let disc = (b * b - 4.0 * a * c).sqrt();
    for lambda in [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)] {
        let omega = lambda.sqrt();
        // (K − λM) v = 0: v from the first row.
        let v = [-(k[0][1] - lambda * m[0][1]), k[0][0] - lambda * m[0][0]];
        let norm = v[0].hypot(v[1]);
        let amp = 1e-4 / norm;
        let mut start = p;
        start.initial_angles = [q0()[0] + amp * v[0], q0()[1] + amp * v[1]];
        let mut sim = Simulator::new(&start, &Inputs::at_rest(q0()), 0.0).unwrap();
        let period = 2.0 * std::f64::consts::PI / omega;
        let n = 300;
        let mut worst = 0.0_f64;
        for i in 1..=n {
            let t = 3.0 * period * i as f64 / n as f64;
            sim.advance(t - sim.time()).unwrap();
            for (j, vj) in v.iter().enumerate() {
                let want = amp * vj * (omega * t).cos();
                worst = worst.max((sim.state().q[j] - q0()[j] - want).abs());
            }
        }
        eprintln!(
            "mode ω = {omega:.3} rad/s (period {period:.3} s): off v cos ωt by {worst:.2e} rad"
        );
        // Second order in the 1e-4 rad amplitude: the arm is not linear.
        assert!(worst < 1e-3 * 1e-4, "mode {omega}: {worst}");
    }
}

#[test]
fn without_stiffness_and_viscosity_energy_is_conserved() {
    let p = Parameters {
        stiffness: [[0.0; 2]; 2],
        viscosity: [[0.0; 2]; 2],
        initial_velocities: [1.5, -2.5],
        ..Parameters::default()
    };
    let mut sim = Simulator::new(&p, &Inputs::at_rest(q0()), 0.0).unwrap();
    let e0 = sim.kinetic_energy();
    let mut worst = 0.0_f64;
    let mut elbow_travel = 0.0_f64;
    let mut elbow = q0()[1];
    for _ in 0..1000 {
        sim.advance(0.01).unwrap();
        worst = worst.max((sim.kinetic_energy() - e0).abs() / e0);
        elbow_travel += (sim.state().q[1] - elbow).abs();
        elbow = sim.state().q[1];
    }
    eprintln!(
        "free arm, 10 s: relative energy error up to {worst:.2e}, elbow travel {elbow_travel:.1} rad"
    );
    assert!(worst < 1e-9, "{worst}");
    // It did move: the elbow turned through more than a revolution in all.
    assert!(elbow_travel > 6.3, "{elbow_travel}");
}

/// A constant force on the hand: the arm settles where the springs balance
/// it, K (q_eq − q) + J(q)ᵀ F = 0, at rest.
#[test]
fn a_hand_force_is_balanced_by_the_joint_springs() {
    let p = Parameters::default();
    let f = [3.0, -2.0];
    let u = Inputs {
        hand_force: f,
        ..Inputs::at_rest(q0())
    };
    let mut sim = Simulator::new(&p, &u, 0.0).unwrap();
    sim.advance(30.0).unwrap();
    let q = sim.state().q;
    let j = arm::jacobian(&p, q);
    let tau = joint_torque(&p, &u, q, sim.state().qd);
    let residual = [
        tau[0] + j[0][0] * f[0] + j[1][0] * f[1],
        tau[1] + j[0][1] * f[0] + j[1][1] * f[1],
    ];
    let moved = (q[0] - q0()[0]).hypot(q[1] - q0()[1]);
    eprintln!("hand force (3, -2) N: the arm gave {moved:.4} rad, residual torque {residual:?}");
    assert!(moved > 0.01, "{moved}");
    assert!(
        residual[0].abs() < 1e-9 && residual[1].abs() < 1e-9,
        "{residual:?}"
    );
    assert!(sim.state().qd.iter().all(|v| v.abs() < 1e-9));
    // And the outputs agree with the state: no acceleration left.
    let o = sim.outputs();
    let acc = arm::joint_acceleration_with(&p, &Trig::new(q), o.angular_velocity, o.torque, f);
    assert_eq!(o.angular_acceleration, acc);
    assert!(acc.iter().all(|a| a.abs() < 1e-8), "{acc:?}");
}

fn ellipse_run(p: &Parameters, h: f64) -> Vec<[f64; 2]> {
    let mut start = *p;
    start.initial_angles = ellipse_inputs(p, 0.0).angle;
    let mut sim = Simulator::new(&start, &ellipse_inputs(p, 0.0), 0.0).unwrap();
    let mut hand = Vec::new();
    for n in 0..10_000 {
        let t = n as f64 * h;
        let (u, u1) = (ellipse_inputs(p, t), ellipse_inputs(p, t + h));
        sim.set_inputs(&u);
        sim.set_input_rates(&flash_support::rates(&u, &u1, h));
        sim.advance(h).unwrap();
        hand.push(sim.outputs().hand);
    }
    hand
}

/// The default 2 ms step against a ten times finer one over the 10 s
/// ellipse (the inputs ramp over each 1 ms communication step in both).
#[test]
fn the_default_step_is_converged() {
    let p = Parameters::default();
    let coarse = ellipse_run(&p, 0.001);
    let mut fine_p = p;
    fine_p.integration_step = p.integration_step / 10.0;
    let fine = ellipse_run(&fine_p, 0.001);
    let worst = coarse
        .iter()
        .zip(&fine)
        .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
        .fold(0.0, f64::max);
    let span = coarse.iter().map(|h| h[0]).fold(f64::MIN, f64::max)
        - coarse.iter().map(|h| h[0]).fold(f64::MAX, f64::min);
    eprintln!("2 ms vs 0.2 ms over the 10 s ellipse: {worst:.2e} m (hand x spans {span:.3} m)");
    assert!(span > 0.1, "{span}");
    assert!(worst < 1e-7, "{worst}");
}

#[test]
fn a_saved_state_continues_bit_for_bit() {
    let p = Parameters::default();
    let mut a = Simulator::new(&p, &ellipse_inputs(&p, 0.0), 0.0).unwrap();
    let rates = Inputs {
        angle: [0.3, -0.2],
        velocity: [0.1, 0.1],
        hand_force: [1.0, 0.0],
    };
    a.set_input_rates(&rates);
    a.advance(0.5).unwrap();
    a.set_input_rates(&rates);
    let mut bytes = Vec::new();
    a.serialize(&mut bytes);
    let (mut b, used) = Simulator::deserialize(&p, &bytes).unwrap();
    assert_eq!(used, bytes.len());
    assert_eq!(a, b);
    a.advance(0.5).unwrap();
    b.advance(0.5).unwrap();
    assert_eq!(a.outputs(), b.outputs());
    // Refused: other magic, short input, non-finite values.
    assert!(Simulator::deserialize(&p, b"LARMSTAT\x01\x00\x00\x00").is_err());
    assert!(Simulator::deserialize(&p, &bytes[..bytes.len() - 1]).is_err());
    let mut nan = bytes.clone();
    let at = nan.len() - 8;
    nan[at..].copy_from_slice(&f64::NAN.to_le_bytes());
    assert!(Simulator::deserialize(&p, &nan).is_err());
}

#[test]
fn bad_parameters_are_named() {
    let mut p = Parameters::default();
    p.forearm.mass = 0.0;
    let e = Simulator::new(&p, &Inputs::default(), 0.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid parameter: forearm.mass = 0: must be positive"
    );
    let mut p = Parameters::default();
    p.stiffness[1][0] = f64::INFINITY;
    let e = Simulator::new(&p, &Inputs::default(), 0.0).unwrap_err();
    assert!(
        e.to_string().contains("stiffness.elbow_shoulder = inf"),
        "{e}"
    );
}

/// A stiffness with a negative eigenvalue pushes the arm away: the step is
/// refused with the divergence named, the last good state kept.
#[test]
fn an_unstable_stiffness_diverges_with_a_clear_error() {
    let p = Parameters {
        stiffness: [[-50.0, 0.0], [0.0, -50.0]],
        viscosity: [[0.0; 2]; 2],
        initial_angles: [q0()[0] + 0.01, q0()[1]],
        ..Parameters::default()
    };
    let mut sim = Simulator::new(&p, &Inputs::at_rest(q0()), 0.0).unwrap();
    let e = sim.advance(100.0).unwrap_err().to_string();
    assert!(e.contains("diverged"), "{e}");
    assert!(sim.state().q.iter().all(|v| v.is_finite()));
}

/// A diverged step taken back to its mark leaves the simulator as a copy
/// made before it: equal, the same bytes, the same continuation.
#[test]
fn a_diverged_step_taken_back_is_exactly_the_simulator_before_it() {
    let p = Parameters {
        stiffness: [[-50.0, 0.0], [0.0, -50.0]],
        viscosity: [[0.0; 2]; 2],
        initial_angles: [q0()[0] + 0.01, q0()[1]],
        ..Parameters::default()
    };
    let bytes_of = |s: &Simulator| {
        let mut out = Vec::new();
        s.serialize(&mut out);
        out
    };
    let mut sim = Simulator::new(&p, &Inputs::at_rest(q0()), 0.0).unwrap();
    sim.advance(0.1).unwrap();
    let before = sim.clone();
    sim.mark_step_start();
    assert!(!sim.clone().is_marked(), "a copy starts unmarked");
    sim.set_inputs(&Inputs {
        hand_force: [3.0, 0.0],
        ..Inputs::at_rest(q0())
    });
    sim.set_input_rates(&Inputs {
        angle: [0.1, 0.0],
        ..Inputs::default()
    });
    assert!(sim.advance(100.0).is_err());
    assert!(
        sim.time() > before.time() + 50.0 * p.integration_step,
        "{}",
        sim.time()
    );
    assert!(sim.undo_to_mark());
    assert!(!sim.undo_to_mark(), "a mark is used once");
    assert_eq!(sim, before);
    assert_eq!(bytes_of(&sim), bytes_of(&before));
    let mut copy = before.clone();
    for s in [&mut sim, &mut copy] {
        s.set_input_rates(&Inputs {
            velocity: [0.2, -0.1],
            ..Inputs::default()
        });
        s.advance(0.05).unwrap();
    }
    assert_eq!(sim.outputs(), copy.outputs());
    assert_eq!(bytes_of(&sim), bytes_of(&copy));
}
