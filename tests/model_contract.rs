//! What the FMI layer and every master rely on from the Rust model, checked
//! without FFI: parameters that cannot be simulated are refused with the
//! parameter named, errors say what went wrong, the accessors report the
//! simulation, `advance` sub-steps evenly and ignores empty steps, input
//! ramps run from the current time, and the isometric hand force includes
//! the external force and its rate.

use lambda_arm::model::params::{InvalidParameter, SHOULDER};
use lambda_arm::model::statics::{self, StaticsError};
use lambda_arm::model::{InputRates, Inputs, Parameters, SimError, Simulator, Undo, MUSCLE_COUNT};

fn default_inputs(p: &Parameters) -> Inputs {
    Inputs {
        lambda: statics::equilibrium_lambda(p, p.initial_angles).unwrap(),
        hand_force: [0.0; 2],
    }
}

/// The parameter `validate` names for `p`, if it refuses it.
fn refused(p: &Parameters) -> Option<String> {
    p.validate().err().map(|e| e.name)
}

#[test]
fn parameters_that_cannot_be_simulated_are_refused_by_name() {
    let ok = Parameters::default();
    assert_eq!(ok.validate(), Ok(()));
    let with = |f: &dyn Fn(&mut Parameters)| {
        let mut p = ok.clone();
        f(&mut p);
        refused(&p)
    };
    let step = Some("integration.step".to_string());
    assert_eq!(with(&|p| p.integration_step = 0.0), step);
    assert_eq!(with(&|p| p.integration_step = -1e-3), step);
    assert_eq!(with(&|p| p.integration_step = f64::NAN), step);
    let delay = Some("muscle.reflex_delay".to_string());
    assert_eq!(with(&|p| p.law.reflex_delay = -1e-3), delay);
    assert_eq!(with(&|p| p.law.reflex_delay = f64::INFINITY), delay);
    // A delay is zero or at least one integration step.
    assert_eq!(with(&|p| p.law.reflex_delay = 0.0), None);
    assert_eq!(with(&|p| p.law.reflex_delay = p.integration_step), None);
    assert_eq!(
        with(&|p| p.law.reflex_delay = 0.999 * p.integration_step),
        delay
    );
    assert_eq!(
        with(&|p| p.law.force_time_constant = 0.0),
        Some("muscle.force_time_constant".into())
    );
    for (seg, name) in [(0, "upper_arm"), (1, "forearm")] {
        for field in ["length", "mass", "inertia"] {
            for bad in [0.0, -1.0, f64::NAN] {
                let got = with(&|p| {
                    let segment = if seg == 0 {
                        &mut p.upper_arm
                    } else {
                        &mut p.forearm
                    };
                    match field {
                        "length" => segment.length = bad,
                        "mass" => segment.mass = bad,
                        _ => segment.inertia = bad,
                    }
                });
                assert_eq!(
                    got,
                    Some(format!("{name}.{field}")),
                    "{name}.{field} = {bad}"
                );
            }
            // Tiny but positive is fine.
            let got = with(&|p| {
                let segment = if seg == 0 {
                    &mut p.upper_arm
                } else {
                    &mut p.forearm
                };
                match field {
                    "length" => segment.length *= 0.999,
                    "mass" => segment.mass = 1e-9,
                    _ => segment.inertia = 1e-9,
                }
            });
            assert_eq!(got, None, "{name}.{field} small and positive");
        }
    }
    assert_eq!(
        with(&|p| p.muscles[3].rest_length = 0.0),
        Some("triceps_lateral.rest_length".into())
    );
    // The held hand must be reachable: not beyond l1 + l2, not inside |l1 − l2|.
    let iso = |hand: [f64; 2]| {
        with(&|p| {
            p.isometric.enabled = true;
            p.isometric.hand = hand;
        })
    };
    assert_eq!(iso([0.0, 0.40]), None);
    assert_eq!(iso([0.80, 0.0]), Some("isometric.hand.x".into()));
    assert_eq!(iso([0.0, 0.10]), Some("isometric.hand.x".into()));
    // Not checked when the hand is free.
    assert_eq!(with(&|p| p.isometric.hand = [5.0, 5.0]), None);
}

#[test]
fn errors_name_the_variable_the_value_and_the_reason() {
    let e = InvalidParameter {
        name: "integration.step".into(),
        value: 0.0,
        reason: "must be positive",
    };
    assert_eq!(e.to_string(), "integration.step = 0: must be positive");
    let p = Parameters {
        integration_step: 0.0,
        ..Parameters::default()
    };
    let e = Simulator::new(&p, &default_inputs(&Parameters::default()), 0.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid parameter: integration.step = 0: must be positive"
    );
    assert_eq!(
        StaticsError::OutOfReach([1.0, 2.0]).to_string(),
        "position (1, 2) m is out of reach"
    );
    assert_eq!(
        StaticsError::Uncontrollable { joint: SHOULDER }.to_string(),
        "no muscle crossing the shoulder can develop force (ρ·c·f(0) is not positive for any \
         of them), so no λ set can hold the posture"
    );
    assert!(StaticsError::NoConvergence { residual: 0.5 }
        .to_string()
        .contains("did not converge (torque residual 5e-1 N m)"));
    let e = SimError::Diverged {
        time: 2.5,
        last_good_time: 2.4,
        what: "joint speed".into(),
    };
    assert_eq!(
        e.to_string(),
        "the simulation diverged at t = 2.5 s (joint speed); the state at t = 2.4 s is kept"
    );
    assert!(SimError::NotFinite("x".into())
        .to_string()
        .contains("non-finite initial value of x"));
    // Forces that overflow at the start are refused as such.
    let mut p = Parameters::default();
    p.law.c = 1000.0;
    let inputs = Inputs {
        lambda: [-1.0; MUSCLE_COUNT],
        hand_force: [0.0; 2],
    };
    assert_eq!(
        Simulator::new(&p, &inputs, 0.0).unwrap_err(),
        SimError::NotFinite("the initial muscle forces".into())
    );
}

#[test]
fn the_accessors_report_the_simulation() {
    // Not the defaults, so that `params` cannot pass by returning them.
    let p = Parameters {
        cocontraction: 0.012,
        ..Parameters::default()
    };
    let inputs = default_inputs(&p);
    let mut sim = Simulator::new(&p, &inputs, 0.25).unwrap();
    assert_eq!(sim.params(), &p);
    assert_eq!(sim.time(), 0.25);
    assert_eq!(sim.inputs(), &inputs);
    assert_eq!(sim.state().q, p.initial_angles);
    assert_eq!(
        sim.equilibrium_lambda(),
        &statics::equilibrium_lambda(&p, p.initial_angles).unwrap()
    );
    assert_eq!(sim.equilibrium_error(), None);
    let mut rates = InputRates::default();
    rates.lambda[1] = 0.003;
    sim.set_input_rates(&rates);
    assert_eq!(sim.input_rates(), &rates);
    let mut moving = p.clone();
    moving.initial_velocities = [0.4, -0.9];
    let sim = Simulator::new(&moving, &inputs, 0.0).unwrap();
    let s = sim.state();
    assert_eq!(
        sim.kinetic_energy(),
        lambda_arm::model::arm::kinetic_energy(&moving, s.q, s.qd)
    );
    assert!(sim.kinetic_energy() > 0.01);
    // No active muscle force, away from the reference posture where the
    // passive forces pull: nothing can hold it, and the simulator says why.
    // (At the reference posture itself the limp arm is held trivially.)
    let mut limp = p.clone();
    for m in &mut limp.muscles {
        m.rho = 0.0;
    }
    limp.initial_angles = [60f64.to_radians(), 110f64.to_radians()];
    let sim = Simulator::new(&limp, &inputs, 0.0).unwrap();
    assert!(
        matches!(
            sim.equilibrium_error(),
            Some(StaticsError::Uncontrollable { .. })
        ),
        "{:?}",
        sim.equilibrium_error()
    );
    assert_eq!(
        sim.equilibrium_lambda(),
        &statics::cocontraction_lambda(&limp, limp.initial_angles, limp.cocontraction)
    );
}

fn history_times(sim: &Simulator) -> Vec<f64> {
    sim.history().iter().map(|s| s.time).collect()
}

#[test]
fn advance_sub_steps_evenly_no_longer_than_the_integration_step() {
    // The contract is the sub-stepping rule, whatever the default step: at
    // 2 ms the cases below are easy to count.
    let p = Parameters {
        integration_step: 0.002,
        ..Parameters::default()
    };
    let mut sim = Simulator::new(&p, &default_inputs(&p), 0.0).unwrap();
    assert_eq!(history_times(&sim), [0.0]);
    // 10 ms at 2 ms: five sub-steps; 4 ms: two (not three); 5 ms: three of 5/3 ms.
    sim.advance(0.010).unwrap();
    sim.advance(0.004).unwrap();
    sim.advance(0.005).unwrap();
    let want = [
        0.0,
        0.002,
        0.004,
        0.006,
        0.008,
        0.010,
        0.012,
        0.014,
        0.015_666_666_666_666_667,
        0.017_333_333_333_333_333,
        0.019,
    ];
    let got = history_times(&sim);
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 1e-15, "{got:?}");
    }
    assert_eq!(sim.time(), 0.019);
    // The delay line keeps one sample at or before t − d and no more.
    for _ in 0..100 {
        sim.advance(0.01).unwrap();
    }
    let t = sim.time() - p.law.reflex_delay;
    let h = sim.history();
    assert!(
        h[0].time <= t + 1e-12 && h[1].time > t,
        "{:?}",
        history_times(&sim)
    );
    assert_eq!(h.back().unwrap().time, sim.time());
}

#[test]
fn advance_ends_exactly_at_t0_plus_h() {
    // Where n (h/n) rounds away from h, the last sub-step still ends at
    // t0 + h, so the plant's time never drifts from the master's.
    let p = Parameters {
        integration_step: 0.0005,
        ..Parameters::default()
    };
    let inputs = default_inputs(&p);
    let mut rounding_would_drift = 0;
    for i in 1..400 {
        let (t0, h) = (0.00137 * i as f64, 0.00123 * (i % 37 + 1) as f64);
        let mut sim = Simulator::new(&p, &inputs, t0).unwrap();
        sim.advance(h).unwrap();
        assert_eq!(sim.time(), t0 + h, "t0 = {t0}, h = {h}");
        let n = (h / p.integration_step * (1.0 - 1e-12)).ceil();
        if t0 + n * (h / n) != t0 + h {
            rounding_would_drift += 1;
        }
    }
    assert!(rounding_would_drift > 0, "no case tells the last end apart");
}

#[test]
fn clone_from_copies_the_whole_simulator() {
    let p = Parameters::default();
    let mut inputs = default_inputs(&p);
    let mut a = Simulator::new(&p, &inputs, 0.0).unwrap();
    inputs.lambda[0] -= 0.002;
    a.set_inputs(&inputs);
    a.advance(0.05).unwrap();
    let mut other = p.clone();
    other.cocontraction = 0.015;
    let mut b = Simulator::new(&other, &default_inputs(&other), 1.0).unwrap();
    b.clone_from(&a);
    assert_eq!(b, a);
    a.advance(0.05).unwrap();
    b.advance(0.05).unwrap();
    assert_eq!(b.outputs(), a.outputs());
    assert_eq!(b.time(), a.time());
}

#[test]
fn empty_negative_and_non_finite_steps_change_nothing() {
    let p = Parameters::default();
    let mut inputs = default_inputs(&p);
    inputs.lambda[2] -= 0.003;
    let mut sim = Simulator::new(&p, &inputs, 0.0).unwrap();
    sim.advance(0.05).unwrap();
    let before = sim.clone();
    for h in [0.0, -0.01, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(sim.advance(h).is_ok(), "advance({h})");
        assert_eq!(sim, before, "advance({h}) changed the simulator");
    }
}

#[test]
fn input_ramps_run_from_the_current_time() {
    let mut p = Parameters::default();
    p.isometric.enabled = true;
    let q = lambda_arm::model::arm::inverse_kinematics(&p, p.isometric.hand).unwrap();
    let mut inputs = Inputs {
        lambda: statics::equilibrium_lambda(&p, q).unwrap(),
        hand_force: [3.0, -1.0],
    };
    let mut sim = Simulator::new(&p, &inputs, 0.0).unwrap();
    sim.advance(0.2).unwrap();
    // Held at equilibrium: the hand pushes only with the external force.
    let o = sim.outputs();
    assert!(
        (o.hand_force[0] - 3.0).abs() < 1e-9 && (o.hand_force[1] + 1.0).abs() < 1e-9,
        "{:?}",
        o.hand_force
    );
    let rates = InputRates {
        lambda: [0.0, 0.0, -0.01, 0.0, 0.0, 0.0],
        hand_force: [1.0, -2.0],
    };
    sim.set_input_rates(&rates);
    let o = sim.outputs();
    assert!(
        (o.hand_force_derivative[0] - 1.0).abs() < 1e-9,
        "{:?}",
        o.hand_force_derivative
    );
    assert!(
        (o.hand_force_derivative[1] + 2.0).abs() < 1e-9,
        "{:?}",
        o.hand_force_derivative
    );
    sim.advance(0.1).unwrap();
    inputs.lambda[2] -= 0.001;
    inputs.hand_force = [3.1, -1.2];
    for i in 0..MUSCLE_COUNT {
        assert!(
            (sim.inputs().lambda[i] - inputs.lambda[i]).abs() < 1e-15,
            "λ {i}"
        );
    }
    for k in 0..2 {
        assert!(
            (sim.inputs().hand_force[k] - inputs.hand_force[k]).abs() < 1e-12,
            "{:?}",
            sim.inputs()
        );
    }
    assert_eq!(sim.input_rates(), &InputRates::default());
}

#[test]
fn a_step_too_short_to_move_the_time_changes_nothing() {
    // Found by tests/hardening_proptest.rs: fmi2DoStep by 5e-324 s after a
    // 1 ms step. The time cannot move, so neither may the state, the delay
    // line or AB2's previous step, and the simulator still round-trips.
    let p = Parameters::default();
    let mut sim = Simulator::new(&p, &default_inputs(&p), 0.0).unwrap();
    sim.advance(0.001).unwrap();
    let before = sim.clone();
    sim.advance(5e-324).unwrap();
    assert_eq!(sim, before);
    let mut bytes = Vec::new();
    sim.serialize(&mut bytes);
    let (restored, _) = Simulator::deserialize(&p, &bytes).unwrap();
    assert_eq!(restored, sim);
}

#[test]
fn a_state_claiming_a_huge_delay_line_is_refused_without_allocating_it() {
    // A hostile or corrupted FMU state must be refused, not abort the
    // master on a gigantic allocation: every u32 equal to the delay line's
    // length is replaced by u32::MAX (one of them is the sample count).
    let p = Parameters::default();
    let mut sim = Simulator::new(&p, &default_inputs(&p), 0.0).unwrap();
    for _ in 0..50 {
        sim.advance(1e-3).unwrap();
    }
    let mut bytes = Vec::new();
    sim.serialize(&mut bytes);
    let count = (sim.history().len() as u32).to_le_bytes();
    let mut tried = 0;
    for at in 0..bytes.len() - 4 {
        if bytes[at..at + 4] == count {
            let mut bad = bytes.clone();
            bad[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
            // Ok is possible where the match was inside some other value.
            let _ = Simulator::deserialize(&p, &bad);
            tried += 1;
        }
    }
    assert!(tried > 0, "the sample count is not in the state");
    let (back, used) = Simulator::deserialize(&p, &bytes).unwrap();
    assert_eq!(used, bytes.len());
    assert_eq!(back, sim);
}

/// The serialized bytes of `sim` (its whole dynamic part).
fn bytes_of(sim: &Simulator) -> Vec<u8> {
    let mut out = Vec::new();
    sim.serialize(&mut out);
    out
}

/// A simulator 0.2 s into a movement with ramping thresholds: a full delay
/// line and a previous step for AB2.
fn moving(p: &Parameters) -> Simulator {
    let mut inputs = default_inputs(p);
    let mut sim = Simulator::new(p, &inputs, 0.0).unwrap();
    inputs.lambda[0] -= 0.004;
    inputs.lambda[3] += 0.002;
    sim.set_inputs(&inputs);
    for _ in 0..200 {
        sim.set_input_rates(&InputRates {
            lambda: [0.01, 0.0, -0.02, 0.0, 0.005, 0.0],
            hand_force: [0.5, -0.2],
        });
        sim.advance(0.001).unwrap();
    }
    sim
}

/// `a` and `b` go on together through steps with input jumps (Heun
/// restarts), rates and several internal steps, bit for bit.
fn continue_alike(a: &mut Simulator, b: &mut Simulator) {
    let mut u = *a.inputs();
    for k in 0..50 {
        if k % 10 == 0 {
            u.lambda[1] += 0.003;
        }
        for sim in [&mut *a, &mut *b] {
            sim.set_inputs(&u);
            sim.set_input_rates(&InputRates {
                lambda: [0.0, 0.02, 0.0, 0.0, -0.01, 0.0],
                hand_force: [0.0, 1.0],
            });
            sim.advance(if k % 7 == 0 { 0.0037 } else { 0.001 })
                .unwrap();
        }
        u = *a.inputs();
        assert_eq!(a.outputs(), b.outputs(), "step {k}");
        assert_eq!(bytes_of(a), bytes_of(b), "step {k}");
    }
    assert_eq!(a.heun_steps(), b.heun_steps());
}

/// A diverged step, taken back to its mark, leaves the simulator exactly as
/// a copy made before it: equal, the same bytes, the same continuation;
/// with the reflex delay (a long delay line, trimmed during the step) and
/// without (a line of one sample, every sample pushed in the step dropped
/// again in it).
#[test]
fn a_diverged_step_taken_back_is_exactly_the_simulator_before_it() {
    for delay in [Parameters::default().law.reflex_delay, 0.0] {
        let mut p = Parameters::default();
        p.law.reflex_delay = delay;
        let mut sim = moving(&p);
        let before = sim.clone();
        let (bytes, heun) = (bytes_of(&sim), sim.heun_steps());
        let _ = before.outputs(); // a clone's caches full, the undone one's empty
        sim.mark_step_start();
        // A threshold jump (a Heun restart) and a hand force growing
        // without bound (a jump, then a ramp) that swings the arm ever faster.
        let mut u = *sim.inputs();
        u.lambda[0] -= 0.02;
        u.hand_force = [50.0, 0.0];
        sim.set_inputs(&u);
        sim.set_input_rates(&InputRates {
            lambda: [0.0; MUSCLE_COUNT],
            hand_force: [0.0, 5000.0],
        });
        let err = sim.advance(10.0).unwrap_err();
        assert!(matches!(err, SimError::Diverged { .. }), "{err}");
        assert!(
            sim.time() > before.time() + 20.0 * p.integration_step,
            "delay {delay}: the step diverged after {} s only",
            sim.time() - before.time()
        );
        let line = |s: &Simulator| s.history().iter().map(|x| x.time).collect::<Vec<_>>();
        assert!(
            sim.history().front().unwrap().time > before.history().back().unwrap().time,
            "delay {delay}: every sample from before the step was dropped in it"
        );
        assert!(sim.heun_steps() > heun, "the jump restarted with Heun");
        assert!(sim.undo_to_mark());
        assert_eq!(sim, before, "delay {delay}");
        assert_eq!(line(&sim), line(&before));
        assert_eq!(bytes_of(&sim), bytes, "delay {delay}");
        assert_eq!(sim.heun_steps(), heun);
        assert!(!sim.is_marked());
        let mut copy = before.clone();
        continue_alike(&mut sim, &mut copy);
    }
}

/// A mark holds over several steps (an FMI 3.0 step with intermediate
/// updates advances once per internal step, inputs set between), and a step
/// that went well can be taken back as well.
#[test]
fn steps_since_the_mark_are_taken_back_together() {
    let p = Parameters::default();
    let mut sim = moving(&p);
    let before = sim.clone();
    sim.mark_step_start();
    let mut u = *sim.inputs();
    for k in 0..40 {
        u.lambda[k % MUSCLE_COUNT] += 0.001;
        sim.set_inputs(&u);
        sim.advance(0.001).unwrap();
    }
    assert!(sim.undo_to_mark());
    assert_eq!(sim, before);
    assert_eq!(bytes_of(&sim), bytes_of(&before));
    let mut copy = before.clone();
    continue_alike(&mut sim, &mut copy);
}

/// Without a mark nothing is taken back: after `drop_mark`, after an undo
/// (a mark is used once), and in a copy of a marked simulator (an FMU state
/// saved mid-step carries no mark).
#[test]
fn without_a_mark_nothing_is_taken_back() {
    let p = Parameters::default();
    let mut sim = moving(&p);
    assert!(!sim.undo_to_mark());
    sim.mark_step_start();
    assert!(sim.is_marked());
    let copy = sim.clone();
    assert!(!copy.is_marked());
    sim.advance(0.01).unwrap();
    sim.drop_mark();
    let after = sim.clone();
    assert!(!sim.undo_to_mark());
    assert_eq!(bytes_of(&sim), bytes_of(&after));
    sim.mark_step_start();
    sim.advance(0.01).unwrap();
    assert!(sim.undo_to_mark());
    assert!(!sim.undo_to_mark());
    assert_eq!(bytes_of(&sim), bytes_of(&after));
}

/// Step sizes and a delay in powers of two, so that the delayed time t − d
/// of every query is exactly a sample's: where the line a mark keeps
/// untrimmed interpolates with u = 1 and the trimmed one returns its first
/// sample. Isometric too: joints at rest give muscle velocities of −0
/// (both moment arms negative), the one place the two differ in a bit.
fn exact_delay_params(isometric: bool) -> Parameters {
    let mut p = Parameters {
        integration_step: 2f64.powi(-10),
        ..Parameters::default()
    };
    p.law.reflex_delay = 32.0 * p.integration_step;
    p.isometric.enabled = isometric;
    p
}

/// A marked step shorter than the delay line defers the line's trimming;
/// one much longer trims it when the line grows to twice its length
/// (keeping the marked samples it drops). Either way the simulator reads
/// the same as an unmarked twin at every point: the outputs (which query
/// the line) bit for bit, a copy and the serialized bytes; after
/// `drop_mark` it equals the twin, line and all, and goes on alike; after
/// `undo_to_mark` it equals the simulator at the mark.
#[test]
fn a_marked_steps_deferred_trimming_changes_nothing_it_can_show() {
    let cases = [
        (Parameters::default(), false),
        (exact_delay_params(false), false),
        (exact_delay_params(true), true),
    ];
    for (p, isometric) in cases {
        let step = p.integration_step;
        // As `moving`, in steps of the integration step.
        let mut start = Simulator::new(&p, &default_inputs(&p), 0.0).unwrap();
        let mut u = *start.inputs();
        u.lambda[0] -= 0.004;
        u.lambda[3] += 0.002;
        start.set_inputs(&u);
        for _ in 0..200 {
            start.set_input_rates(&InputRates {
                lambda: [0.01, 0.0, -0.02, 0.0, 0.005, 0.0],
                hand_force: [0.5, -0.2],
            });
            start.advance(step).unwrap();
        }
        let line_at_mark = start.history().len();
        if p.integration_step == exact_delay_params(false).integration_step {
            let t_minus_d = start.time() - p.law.reflex_delay;
            assert_eq!(start.history().front().unwrap().time, t_minus_d);
        }
        if isometric {
            let last = start.history().back().unwrap();
            assert!(
                last.velocity
                    .iter()
                    .any(|v| v.to_bits() == (-0.0f64).to_bits()),
                "{:?}",
                last.velocity
            );
        }
        // A tenth of the line (deferred all along), and ten times it (the
        // trimming catches up, more than once).
        for substeps in [line_at_mark / 10, 10 * line_at_mark] {
            let what = format!(
                "isometric {isometric}, delay {}, {substeps} steps",
                p.law.reflex_delay
            );
            let mut marked = start.clone();
            let mut twin = start.clone();
            marked.mark_step_start();
            let mut u = *start.inputs();
            let mut longest = 0;
            for k in 0..substeps {
                if k % 7 == 3 {
                    u.lambda[k % MUSCLE_COUNT] += 0.001;
                }
                for sim in [&mut marked, &mut twin] {
                    sim.set_inputs(&u);
                    sim.advance(step).unwrap();
                }
                longest = longest.max(marked.history().len());
                assert_eq!(marked.outputs(), twin.outputs(), "{what}: step {k}");
                assert_eq!(bytes_of(&marked), bytes_of(&twin), "{what}: step {k}");
            }
            assert!(marked.is_marked());
            assert_eq!(marked.clone(), twin, "{what}: a copy starts unmarked");
            if substeps < line_at_mark {
                assert_eq!(
                    marked.history().len(),
                    line_at_mark + substeps,
                    "{what}: nothing was trimmed while marked"
                );
            } else {
                assert!(
                    marked.history().front().unwrap().time > start.time(),
                    "{what}: every sample from before the mark was dropped"
                );
                assert!(
                    longest <= 2 * line_at_mark + 3,
                    "{what}: the line grew to {longest} samples, from {line_at_mark}"
                );
            }
            marked.drop_mark();
            assert!(!marked.is_marked());
            assert_eq!(marked, twin, "{what}: after drop_mark");
            assert_eq!(marked.history(), twin.history(), "{what}");
            continue_alike(&mut marked, &mut twin);

            // The same step taken back.
            let mut back = start.clone();
            back.mark_step_start();
            for k in 0..substeps {
                let mut v = *back.inputs();
                v.lambda[k % MUSCLE_COUNT] += 0.0005;
                back.set_inputs(&v);
                back.advance(step).unwrap();
            }
            assert!(back.undo_to_mark());
            assert_eq!(back, start, "{what}: undone");
            assert_eq!(bytes_of(&back), bytes_of(&start), "{what}: undone");
            let mut copy = start.clone();
            continue_alike(&mut back, &mut copy);

            // A mark made over one (its deferred trimming done first) takes
            // back to itself.
            let mut remarked = start.clone();
            remarked.mark_step_start();
            for _ in 0..substeps {
                remarked.advance(step).unwrap();
            }
            let at_second_mark = remarked.clone();
            remarked.mark_step_start();
            assert_eq!(remarked, at_second_mark, "{what}");
            remarked.advance(3.0 * step).unwrap();
            assert!(remarked.undo_to_mark());
            assert_eq!(
                remarked, at_second_mark,
                "{what}: undone to the second mark"
            );
        }
    }
}
