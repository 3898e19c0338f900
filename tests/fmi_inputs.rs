//! fmi2SetRealInputDerivatives: a first-order ramp of the inputs over the
//! next fmi2DoStep.

mod fmi_support;

use fmi_support::*;
use host::Status;

#[test]
fn a_ramp_ends_at_start_plus_rate_times_h_and_matches_small_held_steps() {
    let del = vr("deltoid.lambda");
    let fx = vr("hand.external_force.x");
    let (r_lambda, r_force) = (-0.05, 20.0); // m/s, N/s
    let h = 0.2;
    let hand = [vr("hand.x"), vr("hand.y")];

    let mut ramp = running("ramp");
    let start = ramp.get_real(&[del, fx]).unwrap();
    let p0 = ramp.get_real(&hand).unwrap();
    ramp.set_real_input_derivatives(&[del, fx], 1, &[r_lambda, r_force])
        .unwrap();
    assert_eq!(ramp.do_step(0.0, h).unwrap(), Status::Ok);
    let end = ramp.get_real(&[del, fx]).unwrap();
    assert!(
        (end[0] - (start[0] + r_lambda * h)).abs() < 1e-15,
        "λ at the end {}",
        end[0]
    );
    assert!(
        (end[1] - (start[1] + r_force * h)).abs() < 1e-12,
        "force at the end {}",
        end[1]
    );
    let p_ramp = ramp.get_real(&hand).unwrap();

    // The same ramp as many short steps, each holding the ramp's value at
    // its midpoint (a second-order approximation of the ramp).
    let mut held = running("held");
    let n = 400;
    let dt = h / n as f64;
    let mut t = 0.0;
    for k in 0..n {
        let mid = (k as f64 + 0.5) * dt;
        held.set_real(
            &[del, fx],
            &[start[0] + r_lambda * mid, start[1] + r_force * mid],
        )
        .unwrap();
        assert_eq!(held.do_step(t, dt).unwrap(), Status::Ok);
        t = held.get_real(&[vr("time")]).unwrap()[0];
    }
    let p_held = held.get_real(&hand).unwrap();
    let moved = ((p_ramp[0] - p0[0]).powi(2) + (p_ramp[1] - p0[1]).powi(2)).sqrt();
    let diff = ((p_ramp[0] - p_held[0]).powi(2) + (p_ramp[1] - p_held[1]).powi(2)).sqrt();
    println!("hand moved {moved:.4e} m; ramp vs 400 held midpoint steps differ by {diff:.3e} m");
    assert!(
        moved > 1e-3,
        "the ramp must move the hand (moved {moved} m)"
    );
    // Tolerance: 1 µm, i.e. < 0.1 % of the movement; the held-step staircase
    // is off the ramp by at most |r| dt / 2 = 1.25e-5 m of λ for dt = 0.5 ms.
    assert!(diff < 1e-6, "ramp vs held steps: {diff} m apart");
    // The holding-constant run (no ramp) is clearly different: the test can fail.
    let mut constant = running("constant");
    constant
        .set_real(
            &[del, fx],
            &[start[0] + r_lambda * h, start[1] + r_force * h],
        )
        .unwrap();
    constant.do_step(0.0, h).unwrap();
    let p_const = constant.get_real(&hand).unwrap();
    let off = ((p_ramp[0] - p_const[0]).powi(2) + (p_ramp[1] - p_const[1]).powi(2)).sqrt();
    assert!(
        off > 10.0 * diff.max(1e-7),
        "a step input is not a ramp: {off} m"
    );
}

#[test]
fn the_rate_applies_to_the_next_step_only() {
    let del = vr("deltoid.lambda");
    let mut inst = running("one-step");
    let l0 = inst.get_real(&[del]).unwrap()[0];
    inst.set_real_input_derivatives(&[del], 1, &[0.1]).unwrap();
    inst.do_step(0.0, 0.01).unwrap();
    let l1 = inst.get_real(&[del]).unwrap()[0];
    assert!((l1 - (l0 + 0.001)).abs() < 1e-15);
    inst.do_step(0.01, 0.01).unwrap();
    assert_eq!(
        inst.get_real(&[del]).unwrap()[0],
        l1,
        "held after the ramp step"
    );
    // Set after the derivative: the ramp starts from the new value.
    inst.set_real_input_derivatives(&[del], 1, &[-0.1]).unwrap();
    inst.set_real(&[del], &[0.2]).unwrap();
    inst.do_step(0.02, 0.01).unwrap();
    assert!((inst.get_real(&[del]).unwrap()[0] - 0.199).abs() < 1e-15);
}

#[test]
fn derivatives_set_in_initialization_mode_ramp_the_first_step() {
    let fy = vr("hand.external_force.y");
    let mut inst = fmu().instantiate("init-ramp", true).unwrap();
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real_input_derivatives(&[fy], 1, &[-10.0]).unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 0.1).unwrap();
    assert!((inst.get_real(&[fy]).unwrap()[0] + 1.0).abs() < 1e-12);
}
