//! Every way a master can misuse the FMU: each is an fmi2Error (or, where the
//! standard says so, fmi2Discard) with a message naming what was wrong, and
//! nothing of a refused call is applied.

mod fmi_support;

use fmi_support::*;
use host::{HostError, Instance, Status};
use lambda_arm::model::{MUSCLE_COUNT, MUSCLE_NAMES};
use std::ptr;

fn expect_error(r: Result<impl std::fmt::Debug, HostError>, parts: &[&str]) {
    let e = r.expect_err("the call must fail");
    assert_eq!(e.status(), Some(Status::Error), "{e}");
    let text = error_text(&e);
    for p in parts {
        assert!(text.contains(p), "message {text:?} lacks {p:?}");
    }
}

fn initializing(name: &str) -> Instance<'static> {
    let mut inst = fmu().instantiate(name, true).unwrap();
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst
}

#[test]
fn non_finite_values_are_refused_and_the_old_value_kept() {
    let mut inst = running("nonfinite");
    let pec = vr("pectoralis.lambda");
    let before = inst.get_real(&[pec]).unwrap()[0];
    for (x, shown) in [
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (f64::NEG_INFINITY, "-inf"),
    ] {
        expect_error(
            inst.set_real(&[pec], &[x]),
            &["pectoralis.lambda", shown, "not finite"],
        );
        assert_eq!(inst.get_real(&[pec]).unwrap()[0], before);
    }
    // The instance is still usable.
    assert_eq!(inst.do_step(0.0, 0.01).unwrap(), Status::Ok);
}

#[test]
fn out_of_range_values_are_refused_and_the_old_value_kept() {
    let mut inst = initializing("range");
    let pec = vr("pectoralis.lambda");
    let before = inst.get_real(&[pec]).unwrap()[0];
    expect_error(
        inst.set_real(&[pec], &[1.5]),
        &["pectoralis.lambda", "1.5", "range", "[0, 1]"],
    );
    expect_error(
        inst.set_real(&[pec], &[-0.1]),
        &["pectoralis.lambda", "-0.1"],
    );
    assert_eq!(inst.get_real(&[pec]).unwrap()[0], before);
    let cc = vr("cocontraction");
    expect_error(inst.set_real(&[cc], &[0.5]), &["cocontraction", "0.5"]);
    assert_eq!(
        inst.get_real(&[cc]).unwrap()[0],
        lambda_arm::model::Parameters::default().cocontraction
    );
    expect_error(
        inst.set_real(&[vr("hand.external_force.x")], &[2e4]),
        &["hand.external_force.x", "20000"],
    );
}

#[test]
fn a_refused_array_call_applies_nothing() {
    let mut inst = running("atomic");
    let (del, pec, fx) = (
        vr("deltoid.lambda"),
        vr("pectoralis.lambda"),
        vr("hand.external_force.x"),
    );
    let before = inst.get_real(&[del, pec, fx]).unwrap();
    // The first two values are fine, the third is not.
    expect_error(
        inst.set_real(&[del, fx, pec], &[before[0] - 0.01, 5.0, f64::NAN]),
        &["pectoralis.lambda", "NaN"],
    );
    assert_eq!(inst.get_real(&[del, pec, fx]).unwrap(), before);
    expect_error(
        inst.set_real(&[del, 123_456], &[before[0] - 0.01, 0.0]),
        &["123456"],
    );
    assert_eq!(inst.get_real(&[del, pec, fx]).unwrap(), before);
    // And the step uses the old values: same result as an untouched instance.
    let mut fresh = running("atomic-ref");
    assert_eq!(
        bits(&run(&mut inst, 0.0, 0.01, 20)),
        bits(&run(&mut fresh, 0.0, 0.01, 20))
    );
}

#[test]
fn a_refused_input_derivatives_call_applies_nothing() {
    let mut inst = running("atomic-rates");
    let (del, pec) = (vr("deltoid.lambda"), vr("pectoralis.lambda"));
    inst.set_real_input_derivatives(&[del], 1, &[0.1]).unwrap();
    // The first rate is fine, the second is not: neither is applied, and
    // the rate set before stays.
    expect_error(
        inst.set_real_input_derivatives(&[pec, del], 1, &[0.2, f64::NAN]),
        &["deltoid.lambda", "NaN", "not finite"],
    );
    expect_error(
        inst.set_real_input_derivatives(&[pec, 123_456], 1, &[0.2, 0.0]),
        &["123456"],
    );
    let mut reference = running("atomic-rates-ref");
    reference
        .set_real_input_derivatives(&[del], 1, &[0.1])
        .unwrap();
    assert_eq!(
        bits(&run(&mut inst, 0.0, 0.01, 3)),
        bits(&run(&mut reference, 0.0, 0.01, 3))
    );
}

#[test]
fn unknown_value_references_are_named() {
    let mut inst = running("unknown");
    expect_error(
        inst.set_real(&[99_999], &[0.0]),
        &["unknown Real value reference 99999"],
    );
    expect_error(
        inst.get_real(&[99_998]),
        &["unknown Real value reference 99998"],
    );
    expect_error(
        inst.set_boolean(&[7], &[true]),
        &["unknown Boolean value reference 7"],
    );
    expect_error(
        inst.get_boolean(&[8]),
        &["unknown Boolean value reference 8"],
    );
    // No Integer or String variables: any vr is unknown, n = 0 is fine.
    let (c, f) = inst.raw();
    let vrs = [0u32];
    let mut i = [0i32];
    let mut s = [ptr::null::<std::ffi::c_char>()];
    // SAFETY: valid component and arrays of length 1 (or 0).
    unsafe {
        assert_eq!((f.fmi2GetInteger)(c, vrs.as_ptr(), 1, i.as_mut_ptr()), 3);
        assert_eq!((f.fmi2SetInteger)(c, vrs.as_ptr(), 1, i.as_ptr()), 3);
        assert_eq!((f.fmi2GetString)(c, vrs.as_ptr(), 1, s.as_mut_ptr()), 3);
        assert_eq!((f.fmi2SetString)(c, vrs.as_ptr(), 1, s.as_ptr()), 3);
        assert_eq!((f.fmi2GetInteger)(c, ptr::null(), 0, ptr::null_mut()), 0);
        assert_eq!((f.fmi2SetString)(c, ptr::null(), 0, ptr::null()), 0);
    }
    assert!(logged(&inst, &["unknown Integer value reference 0"]));
    assert!(logged(&inst, &["unknown String value reference 0"]));
    // Booleans: isometric is readable.
    assert_eq!(inst.get_boolean(&[vr("isometric")]).unwrap(), vec![false]);
}

#[test]
fn null_arrays_with_n_greater_than_zero_are_named() {
    let inst = running("null");
    let (c, f) = inst.raw();
    let vrs = [vr("hand.x"), vr("hand.y")];
    let mut out = [0.0; 2];
    // SAFETY: NULL arrays are what is tested; the FMU must not touch them.
    unsafe {
        assert_eq!((f.fmi2GetReal)(c, ptr::null(), 2, out.as_mut_ptr()), 3);
        assert_eq!((f.fmi2GetReal)(c, vrs.as_ptr(), 2, ptr::null_mut()), 3);
        assert_eq!((f.fmi2SetReal)(c, vrs.as_ptr(), 2, ptr::null()), 3);
        assert_eq!((f.fmi2SetBoolean)(c, ptr::null(), 1, ptr::null()), 3);
        assert_eq!(
            (f.fmi2SetRealInputDerivatives)(c, vrs.as_ptr(), 2, ptr::null(), out.as_ptr()),
            3
        );
        assert_eq!((f.fmi2GetRealStatus)(c, 2, ptr::null_mut()), 3);
        assert_eq!((f.fmi2GetFMUstate)(c, ptr::null_mut()), 3);
    }
    assert!(logged(
        &inst,
        &["fmi2GetReal", "argument vr is NULL", "n = 2"]
    ));
    assert!(logged(&inst, &["fmi2GetReal", "argument value is NULL"]));
    assert!(logged(&inst, &["fmi2SetReal", "argument value is NULL"]));
    assert!(logged(
        &inst,
        &["fmi2SetRealInputDerivatives", "argument order is NULL"]
    ));
    assert!(logged(
        &inst,
        &["fmi2GetRealStatus", "argument value is NULL"]
    ));
    assert!(logged(
        &inst,
        &["fmi2GetFMUstate", "argument FMUstate is NULL"]
    ));
}

fn illegal(inst: &Instance<'_>, func: &str, state: &str) {
    assert!(
        logged(
            inst,
            &[func, "illegal call sequence", &format!("state {state}")]
        ),
        "no illegal-call message for {func} in {state}: {:?}",
        inst.messages()
    );
}

#[test]
fn calls_in_the_wrong_state_are_illegal() {
    // instantiated
    let mut inst = fmu().instantiate("states", true).unwrap();
    expect_error(
        inst.do_step(0.0, 0.01),
        &["fmi2DoStep", "illegal call sequence (state instantiated)"],
    );
    expect_error(inst.exit_initialization_mode(), &["illegal call sequence"]);
    expect_error(inst.get_real(&[vr("hand.x")]), &["illegal call sequence"]);
    expect_error(inst.terminate(), &["illegal call sequence"]);
    expect_error(inst.last_successful_time(), &["illegal call sequence"]);
    illegal(&inst, "fmi2Terminate", "instantiated");
    // Allowed here: parameters and inputs.
    inst.set_real(&[vr("cocontraction")], &[0.01]).unwrap();
    inst.set_real(&[vr("deltoid.lambda")], &[default_lambda()[1]])
        .unwrap();
    // initializationMode
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    expect_error(
        inst.setup_experiment(0.0, None),
        &[
            "fmi2SetupExperiment",
            "illegal call sequence (state initializationMode)",
        ],
    );
    expect_error(inst.enter_initialization_mode(), &["illegal call sequence"]);
    expect_error(inst.do_step(0.0, 0.01), &["illegal call sequence"]);
    expect_error(inst.terminate(), &["illegal call sequence"]);
    // stepComplete
    inst.exit_initialization_mode().unwrap();
    expect_error(
        inst.setup_experiment(0.0, None),
        &["illegal call sequence (state stepComplete)"],
    );
    expect_error(inst.enter_initialization_mode(), &["illegal call sequence"]);
    expect_error(inst.exit_initialization_mode(), &["illegal call sequence"]);
    expect_error(
        inst.set_real(&[vr("cocontraction")], &[0.02]),
        &["cocontraction", "fixed parameter", "after initialization"],
    );
    expect_error(
        inst.set_boolean(&[vr("isometric")], &[true]),
        &["isometric", "fixed parameter"],
    );
    inst.set_real(&[vr("deltoid.lambda")], &[default_lambda()[1]])
        .unwrap();
    inst.do_step(0.0, 0.01).unwrap();
    // terminated
    inst.terminate().unwrap();
    expect_error(
        inst.do_step(0.01, 0.01),
        &["illegal call sequence (state terminated)"],
    );
    expect_error(
        inst.set_real(&[vr("deltoid.lambda")], &[0.2]),
        &["illegal call sequence"],
    );
    expect_error(inst.terminate(), &["illegal call sequence"]);
    expect_error(inst.enter_initialization_mode(), &["illegal call sequence"]);
    expect_error(
        inst.set_real_input_derivatives(&[vr("deltoid.lambda")], 1, &[0.1]),
        &["illegal call sequence"],
    );
    assert!(inst.get_real(&[vr("hand.x")]).unwrap()[0].is_finite());
    assert!(inst.get_fmu_state().is_ok());
}

#[test]
fn the_independent_variable_calculated_parameters_and_outputs_cannot_be_set() {
    let mut inst = initializing("readonly");
    expect_error(
        inst.set_real(&[vr("time")], &[1.0]),
        &["time", "independent variable", "cannot be set"],
    );
    expect_error(
        inst.set_real(&[vr("pectoralis.equilibrium_lambda")], &[0.1]),
        &["pectoralis.equilibrium_lambda", "calculated parameter"],
    );
    expect_error(
        inst.set_real(&[vr("hand.x")], &[0.1]),
        &["hand.x", "output"],
    );
    expect_error(
        inst.set_real_input_derivatives(&[vr("hand.x")], 1, &[0.1]),
        &["hand.x", "not an input"],
    );
}

#[test]
fn bad_step_sizes_are_refused() {
    let mut inst = running("h");
    for h in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        expect_error(
            inst.do_step(0.0, h),
            &["communicationStepSize", "positive and finite"],
        );
    }
    assert_eq!(inst.do_step(0.0, 0.01).unwrap(), Status::Ok);
}

#[test]
fn a_step_too_long_to_compute_is_refused_at_once() {
    let mut inst = running("huge-h");
    let t0 = std::time::Instant::now();
    for (h, count) in [(1e6, "internal steps"), (1e300, "1e303 internal steps")] {
        expect_error(
            inst.do_step(0.0, h),
            &["communicationStepSize", count, "of 0.001 s", "shorter"],
        );
    }
    assert!(
        t0.elapsed().as_secs_f64() < 1.0,
        "refusing took {:?}",
        t0.elapsed()
    );
    assert_eq!(inst.get_real(&[vr("time")]).unwrap(), vec![0.0]);
    // The longest allowed step is fine (2000 s would be slow in a debug
    // build; a 10 s step shows large steps work).
    assert_eq!(inst.do_step(0.0, 10.0).unwrap(), Status::Ok);
}

#[test]
fn a_wrong_communication_point_is_refused() {
    let mut inst = running("t");
    expect_error(
        inst.do_step(0.5, 0.01),
        &["currentCommunicationPoint = 0.5", "current time 0"],
    );
    inst.do_step(0.0, 0.01).unwrap();
    expect_error(
        inst.do_step(0.0, 0.01),
        &["currentCommunicationPoint = 0", "0.01"],
    );
    expect_error(
        inst.do_step(0.0100001, 0.01),
        &["currentCommunicationPoint"],
    );
    // Within the tolerance it is the same point.
    assert_eq!(inst.do_step(0.01 + 1e-13, 0.01).unwrap(), Status::Ok);
}

#[test]
fn a_step_past_the_stop_time_is_refused() {
    let mut inst = running_until("stop", Some(0.05));
    run(&mut inst, 0.0, 0.01, 4);
    expect_error(inst.do_step(0.04, 0.02), &["stop time 0.05"]);
    assert_eq!(inst.do_step(0.04, 0.01).unwrap(), Status::Ok);
    expect_error(inst.do_step(0.05, 0.01), &["stop time"]);
    let mut bad = fmu().instantiate("stop-before-start", true).unwrap();
    expect_error(
        bad.setup_experiment(1.0, Some(0.5)),
        &["stopTime = 0.5", "startTime = 1"],
    );
    expect_error(bad.setup_experiment(f64::NAN, None), &["startTime"]);
}

#[test]
fn unsupported_functions_log_why() {
    let mut inst = running("unsupported");
    expect_error(
        inst.set_real_input_derivatives(&[vr("deltoid.lambda")], 2, &[0.1]),
        &["order 2", "deltoid.lambda", "only order 1"],
    );
    expect_error(
        inst.set_real_input_derivatives(&[vr("deltoid.lambda")], 1, &[f64::NAN]),
        &["deltoid.lambda", "not finite"],
    );
    let (c, f) = inst.raw();
    let vrs = [vr("hand.x")];
    let order = [1];
    let mut out = [0.0];
    // SAFETY: valid component and arrays.
    unsafe {
        assert_eq!(
            (f.fmi2GetRealOutputDerivatives)(c, vrs.as_ptr(), 1, order.as_ptr(), out.as_mut_ptr()),
            3
        );
        assert_eq!(
            (f.fmi2GetDirectionalDerivative)(
                c,
                vrs.as_ptr(),
                1,
                vrs.as_ptr(),
                1,
                out.as_ptr(),
                out.as_mut_ptr()
            ),
            3
        );
        assert_eq!((f.fmi2CancelStep)(c), 3);
        let mut s = ptr::null();
        // fmi2PendingStatus: the slave cannot answer it (never pending).
        assert_eq!((f.fmi2GetStringStatus)(c, 1, &mut s), 2);
        let mut i = 0;
        assert_eq!((f.fmi2GetIntegerStatus)(c, 0, &mut i), 2);
        let mut st = -1;
        assert_eq!((f.fmi2GetStatus)(c, 1, &mut st), 2);
    }
    assert!(logged(
        &inst,
        &[
            "fmi2GetRealOutputDerivatives",
            "maxOutputDerivativeOrder = 0"
        ]
    ));
    assert!(logged(
        &inst,
        &["fmi2GetDirectionalDerivative", "not provided"]
    ));
    assert!(logged(&inst, &["fmi2CancelStep", "synchronous"]));
    assert!(logged(&inst, &["fmi2GetStringStatus", "cannot be given"]));
    // Nothing of that broke the instance.
    assert_eq!(inst.do_step(0.0, 0.01).unwrap(), Status::Ok);
}

#[test]
fn a_ramp_leaving_the_input_range_is_refused() {
    let mut inst = running("ramp-range");
    let fx = vr("hand.external_force.x");
    inst.set_real_input_derivatives(&[fx], 1, &[2e6]).unwrap();
    expect_error(
        inst.do_step(0.0, 0.01),
        &["hand.external_force.x", "20000", "outside its range"],
    );
    // Nothing was simulated.
    assert_eq!(inst.get_real(&[vr("time")]).unwrap(), vec![0.0]);
    // The same with every input ramping, the others inside their ranges.
    let mut all: Vec<u32> = MUSCLE_NAMES
        .iter()
        .map(|m| vr(&format!("{m}.lambda")))
        .collect();
    all.extend([vr("hand.external_force.y"), fx]);
    let mut rates = vec![1e-3; MUSCLE_COUNT];
    rates.extend([1.0, 2e6]);
    inst.set_real_input_derivatives(&all, 1, &rates).unwrap();
    expect_error(
        inst.do_step(0.0, 0.01),
        &["hand.external_force.x", "20000", "outside its range"],
    );
    assert_eq!(inst.get_real(&[vr("time")]).unwrap(), vec![0.0]);
    // And without the one that leaves, the step is taken: 9000 N ramping
    // at -2e5 N/s for 0.01 s ends at 7000 N, inside [-10000, 10000] (but
    // 11000 N the other way).
    inst.set_real(&[fx], &[9000.0]).unwrap();
    *rates.last_mut().unwrap() = -2e5;
    inst.set_real_input_derivatives(&all, 1, &rates).unwrap();
    assert_eq!(inst.do_step(0.0, 0.01).unwrap(), Status::Ok);
    let [end] = inst.get_real(&[fx]).unwrap()[..] else {
        panic!("one value")
    };
    assert!((end - 7000.0).abs() < 1e-9, "{end}");
}
