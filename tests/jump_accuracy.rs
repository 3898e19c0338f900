//! Controllers that compute λ themselves (issue 16): whether the integrator
//! continues AB2 or restarts with Heun after an input that is not the last
//! ramp's end, the hand stays within 0.1 mm of a run with a 10× finer
//! internal step and the same communication steps, for sinusoidal
//! controllers from 0.5 to 5 Hz (with and without their exact rates), a PD
//! controller on the hand outputs (piecewise constant), λ steps from 0.1
//! to 10 mm and a piecewise-constant hand force. See src/model/sim.rs
//! (`Simulator::rebased`) and docs/model.md, "Integration". Without the
//! re-basing of the previous derivative the piecewise-constant sinusoid
//! at 0.5 Hz is 1.1e-4 m off and the hand force 3.4e-4 m: these tests
//! fail (docs/performance.md).

mod common;
mod jump_support;

use jump_support::*;
use lambda_arm::model::{Inputs, Parameters, Simulator, MUSCLE_COUNT};

/// Issue 9's and issue 16's bound on the hand (m).
const HAND_BOUND: f64 = 1e-4;

fn coarse_and_fine() -> (Parameters, Parameters) {
    let p = Parameters::default();
    let mut fine = p.clone();
    fine.integration_step = p.integration_step / 10.0;
    (p, fine)
}

#[test]
fn sinusoidal_controllers_stay_within_a_tenth_of_a_millimetre() {
    let (p, fine) = coarse_and_fine();
    let rest = rest_lambda(&p);
    for with_rates in [true, false] {
        for hz in [0.5, 1.0, 2.0, 3.0, 5.0] {
            let mut a = at_rest(&p, rest);
            let mut b = at_rest(&fine, rest);
            let coarse = run_sine(&mut a, &rest, hz, with_rates, 3.0);
            let reference = run_sine(&mut b, &rest, hz, with_rates, 3.0);
            let err = max_distance(&coarse, &reference);
            let moved = excursion(&reference);
            println!(
                "sine {hz} Hz, rates {with_rates}: hand moved {moved:.3e} m, differs by {err:.3e} m, {} Heun steps",
                a.heun_steps()
            );
            assert!(moved > 1e-3, "the hand moved only {moved} m at {hz} Hz");
            assert!(err < HAND_BOUND, "{hz} Hz, rates {with_rates}: {err} m");
            // The inputs missed the last ramp's end at every step, and AB2
            // went on: only the start was a Heun step.
            assert_eq!(a.heun_steps(), 1, "{hz} Hz, rates {with_rates}");
        }
    }
}

#[test]
fn a_pd_controller_on_the_hand_stays_within_a_tenth_of_a_millimetre() {
    let (p, fine) = coarse_and_fine();
    let rest = rest_lambda(&p);
    let mut a = at_rest(&p, rest);
    let mut b = at_rest(&fine, rest);
    let coarse = run_pd(&p, &mut a, 4.0);
    let reference = run_pd(&fine, &mut b, 4.0);
    let err = max_distance(&coarse, &reference);
    let moved = excursion(&reference);
    println!(
        "PD: hand moved {moved:.3e} m, differs by {err:.3e} m, {} Heun steps",
        a.heun_steps()
    );
    assert!(moved > 0.02, "the hand moved only {moved} m");
    assert!(err < HAND_BOUND, "PD: {err} m");
    assert_eq!(a.heun_steps(), 1, "PD: restarts after the start");
}

#[test]
fn lambda_steps_stay_within_a_tenth_of_a_millimetre() {
    let (p, fine) = coarse_and_fine();
    let rest = rest_lambda(&p);
    for size in [1e-4, 3e-4, 1e-3, 3e-3, 1e-2] {
        let mut a = at_rest(&p, rest);
        let mut b = at_rest(&fine, rest);
        let coarse = run_step(&mut a, &rest, size, 0.1005, 1.5);
        let reference = run_step(&mut b, &rest, size, 0.1005, 1.5);
        let err = max_distance(&coarse, &reference);
        let moved = excursion(&reference);
        println!(
            "step {size:e} m: hand moved {moved:.3e} m, differs by {err:.3e} m, {} Heun steps",
            a.heun_steps()
        );
        assert!(
            moved > 0.1 * size,
            "a {size} m step moved the hand {moved} m"
        );
        assert!(err < HAND_BOUND, "{size} m step: {err} m");
        // A step of a millimetre or more is a jump: the start and the step
        // are Heun steps; smaller ones are re-based and continue.
        let expected = if size >= 1e-3 { 2 } else { 1 };
        assert_eq!(a.heun_steps(), expected, "{size} m step");
    }
}

#[test]
fn a_piecewise_constant_hand_force_stays_within_a_tenth_of_a_millimetre() {
    let (p, fine) = coarse_and_fine();
    let rest = rest_lambda(&p);
    for hz in [1.0, 5.0] {
        let mut a = at_rest(&p, rest);
        let mut b = at_rest(&fine, rest);
        let coarse = run_hand_force(&mut a, &rest, 5.0, hz, 2.0);
        let reference = run_hand_force(&mut b, &rest, 5.0, hz, 2.0);
        let err = max_distance(&coarse, &reference);
        let moved = excursion(&reference);
        println!(
            "hand force 5 N at {hz} Hz: hand moved {moved:.3e} m, differs by {err:.3e} m, {} Heun steps",
            a.heun_steps()
        );
        assert!(moved > 5e-3, "the hand moved only {moved} m at {hz} Hz");
        assert!(err < HAND_BOUND, "hand force at {hz} Hz: {err} m");
        // The force enters linearly: re-based exactly, AB2 goes on.
        assert_eq!(a.heun_steps(), 1, "hand force at {hz} Hz");
    }
}

/// The plan of a fast ellipse (0.8 rev/s) sent piecewise constant, without
/// its rates, as a controller that adds feedback to a plan sends it: every
/// step moves the λ of muscles that are off (below their threshold) as
/// well as of those that are on, by up to about 0.1 mm. The jump criterion
/// may continue AB2 across the changes of the muscles that stayed off
/// (their excitation tells), so the integration restarts only where a
/// muscle switches on or off with a λ change too large to extrapolate
/// across: 3 times in 3 s, where a bound that took every raised λ of an
/// off muscle for one that may have been on restarted 388 times. The hand
/// stays within the bound either way (1.6e-6 m and 1.4e-6 m).
#[test]
fn a_plan_sent_without_rates_continues_across_muscles_that_stay_off() {
    let run = |p: &Parameters| {
        let (params, command) = common::ellipse_setup(p, 0.8);
        let (lambda, _) = command.at(0.0);
        let u = Inputs {
            lambda,
            hand_force: [0.0; 2],
        };
        let mut sim = Simulator::new(&params, &u, 0.0).unwrap();
        let mut hand = vec![sim.state_outputs().hand];
        let mut off_moved = 0;
        for k in 0..3000 {
            let (lambda, _) = command.at(k as f64 * H);
            let before = *sim.inputs();
            let excitation = sim.full_outputs().muscle_activation;
            off_moved += (0..MUSCLE_COUNT)
                .filter(|&i| excitation[i] == 0.0 && lambda[i] > before.lambda[i])
                .count();
            sim.set_inputs(&Inputs {
                lambda,
                hand_force: [0.0; 2],
            });
            sim.advance(H).expect("step");
            hand.push(sim.state_outputs().hand);
        }
        (hand, sim.heun_steps(), off_moved)
    };
    let (p, fine) = coarse_and_fine();
    let (coarse, heun, off_moved) = run(&p);
    let (reference, _, _) = run(&fine);
    let err = max_distance(&coarse, &reference);
    let moved = excursion(&reference);
    println!(
        "plan without rates: hand moved {moved:.3e} m, differs by {err:.3e} m, {heun} Heun steps, \
         {off_moved} λ raised on muscles that were off"
    );
    assert!(moved > 0.1, "the hand moved only {moved} m");
    assert!(
        off_moved > 500,
        "the workload raised λ of off muscles {off_moved} times"
    );
    assert!(err < HAND_BOUND, "plan without rates: {err} m");
    assert!(heun <= 10, "plan without rates: {heun} Heun steps");
}
