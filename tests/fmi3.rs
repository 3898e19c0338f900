//! The FMI 3.0 Co-Simulation C ABI of LambdaArm.so, through a loader of its
//! own (tests/fmi3_support): life cycle, the state machine (every illegal
//! call answers fmi3Error and leaves the instance Terminated), bad
//! arguments, what a Co-Simulation-only FMU refuses, FMU states, divergence,
//! Event Mode, intermediate updates and logging.

mod fmi3_support;

use std::ffi::{c_char, CString};
use std::ptr;

use fmi3_support::*;
use lambda_arm::fmi::{encode_state, Instance, SavedState};
use lambda_arm::{fmi2, LambdaArm};

#[test]
fn every_function_of_fmi3functions_h_is_exported_and_the_version_is_3_0() {
    assert_eq!(Api3::SYMBOLS.len(), 75);
    let v = unsafe { std::ffi::CStr::from_ptr((api().get_version)()) };
    assert_eq!(v.to_str().unwrap(), "3.0");
}

#[test]
fn a_run_from_instantiation_to_reset() {
    let inst = Inst3::with(
        "life",
        Options {
            logging_on: true,
            ..Options::default()
        },
    );
    // Instantiated: start values, outputs from a simulator built on demand.
    let lam = lambda_vrs();
    let start = inst.get(&lam);
    assert_eq!(
        start,
        lambda_arm::variables::default_inputs().lambda.to_vec()
    );
    let hand0 = inst.get(&[vr("hand.x"), vr("hand.y")]);
    assert!(hand0.iter().all(|x| x.is_finite()));
    inst.set(&[vr("cocontraction")], &[0.012]);
    assert_eq!(inst.get(&[vr("cocontraction")]), vec![0.012]);
    inst.start(0.0, Some(1.0));
    assert!(inst.logged(&["initialized at t = 0 s"]));
    let mut t = 0.0;
    for _ in 0..100 {
        t = inst.step_ok(t, 0.01);
    }
    assert!((t - 1.0).abs() < 1e-12, "{t}");
    assert!((inst.get(&[vr("time")])[0] - 1.0).abs() < 1e-12);
    // Past the stop time: refused, naming it; the instance is Terminated.
    let s = inst.step(t, 0.01);
    assert_eq!(s.status, ERROR);
    assert!(
        inst.logged(&["fmi3DoStep", "stop time"]),
        "{:?}",
        inst.messages()
    );
    assert!(inst.is_terminated());
    // Reset: Instantiated with the start values again.
    inst.ok(inst.reset(), "fmi3Reset");
    assert_eq!(inst.get(&lam), start);
    assert_eq!(inst.get(&[vr("cocontraction")]), vec![0.01]);
    inst.start(0.0, None);
    inst.step_ok(0.0, 0.01);
    inst.ok(inst.terminate(), "fmi3Terminate");
    assert!(inst.get(&[vr("hand.x")])[0].is_finite());
}

/// Calls that bring a fresh instance into a state.
fn in_state(state: &str, inst: &Inst3) {
    match state {
        "Instantiated" => {}
        "Initialization Mode" => inst.ok(inst.enter_init(0.0, None), "enter"),
        "Step Mode" => inst.start(0.0, None),
        "Terminated" => {
            inst.start(0.0, None);
            inst.ok(inst.terminate(), "terminate");
        }
        _ => unreachable!(),
    }
}

type Call = fn(&Inst3) -> Status;

#[test]
fn illegal_calls_answer_error_name_the_state_and_leave_the_instance_terminated() {
    let api = api();
    let do_step: Call = |i| i.step(0.0, 0.01).status;
    let enter_init: Call = |i| i.enter_init(0.0, None);
    let exit_init: Call = |i| i.exit_init();
    let terminate: Call = |i| i.terminate();
    let enter_event: Call = |i| unsafe { (i.api.enter_event_mode)(i.c) };
    let enter_step: Call = |i| unsafe { (i.api.enter_step_mode)(i.c) };
    let update: Call = |i| {
        let mut b = [false; 5];
        let mut t = 0.0;
        let [a, bb, c, d, e] = &mut b;
        unsafe { (i.api.update_discrete_states)(i.c, a, bb, c, d, e, &mut t) }
    };
    let set_input: Call = |i| i.set_status(&[vr("biceps_long.lambda")], &[0.25]);
    let cases: Vec<(&str, &str, Call)> = vec![
        ("Instantiated", "fmi3DoStep", do_step),
        ("Instantiated", "fmi3ExitInitializationMode", exit_init),
        ("Instantiated", "fmi3Terminate", terminate),
        ("Instantiated", "fmi3EnterEventMode", enter_event),
        ("Instantiated", "fmi3EnterStepMode", enter_step),
        ("Instantiated", "fmi3UpdateDiscreteStates", update),
        ("Initialization Mode", "fmi3DoStep", do_step),
        (
            "Initialization Mode",
            "fmi3EnterInitializationMode",
            enter_init,
        ),
        ("Initialization Mode", "fmi3Terminate", terminate),
        ("Initialization Mode", "fmi3EnterStepMode", enter_step),
        ("Step Mode", "fmi3EnterInitializationMode", enter_init),
        ("Step Mode", "fmi3ExitInitializationMode", exit_init),
        ("Step Mode", "fmi3EnterStepMode", enter_step),
        ("Step Mode", "fmi3UpdateDiscreteStates", update),
        ("Terminated", "fmi3DoStep", do_step),
        ("Terminated", "fmi3Terminate", terminate),
        ("Terminated", "fmi3SetFloat64", set_input),
        ("Terminated", "fmi3EnterInitializationMode", enter_init),
    ];
    for (state, func, call) in cases {
        let inst = Inst3::new("illegal");
        in_state(state, &inst);
        let s = call(&inst);
        assert_eq!(s, ERROR, "{func} in {state}");
        let want = format!("{func}: illegal call sequence (state {state})");
        assert!(
            inst.logged(&[&want]),
            "{func} in {state}: {:?}",
            inst.messages()
        );
        assert!(
            inst.is_terminated(),
            "{func} in {state} left it out of Terminated"
        );
        // Reset brings it back, and it runs as a fresh instance.
        inst.ok(inst.reset(), "fmi3Reset");
        inst.start(0.0, None);
        inst.step_ok(0.0, 0.01);
    }
    // Event Mode without eventModeUsed, and a parameter after initialization.
    let inst = Inst3::new("no-events");
    inst.start(0.0, None);
    assert_eq!(enter_event(&inst), ERROR);
    assert!(inst.logged(&["eventModeUsed = false"]));
    let inst = Inst3::new("fixed");
    inst.start(0.0, None);
    assert_eq!(inst.set_status(&[vr("cocontraction")], &[0.02]), ERROR);
    assert!(inst.logged(&["cocontraction is a fixed parameter"]));
    assert!(inst.is_terminated());
    // A NULL instance: error, nothing else.
    assert_eq!(
        unsafe { (api.exit_initialization_mode)(ptr::null_mut()) },
        ERROR
    );
    unsafe { (api.free_instance)(ptr::null_mut()) };
}

#[test]
fn bad_arguments_are_refused_naming_them_and_nothing_is_applied() {
    let lam = vr("biceps_long.lambda");
    let before = lambda_arm::variables::default_inputs().lambda[2];
    let check = |what: &str, call: &dyn Fn(&Inst3) -> Status, parts: &[&str]| {
        let inst = Inst3::new("bad");
        inst.start(0.0, None);
        assert_eq!(call(&inst), ERROR, "{what}");
        assert!(inst.logged(parts), "{what}: {:?}", inst.messages());
        // Terminated, the value unchanged (a refused call applies nothing).
        assert!(inst.is_terminated(), "{what}");
        assert_eq!(inst.get(&[lam]), vec![before], "{what}");
    };
    check(
        "NaN",
        &|i| i.set_status(&[lam, vr("deltoid.lambda")], &[0.2, f64::NAN]),
        &["deltoid.lambda = NaN is not finite"],
    );
    check(
        "out of range",
        &|i| i.set_status(&[lam], &[7.0]),
        &["biceps_long.lambda = 7 is outside its range [0, 1]"],
    );
    check(
        "unknown vr",
        &|i| i.set_status(&[99_999], &[0.0]),
        &["unknown Float64 value reference 99999"],
    );
    check(
        "an output",
        &|i| i.set_status(&[vr("hand.x")], &[0.0]),
        &["hand.x is an output and cannot be set"],
    );
    check(
        "nValues",
        &|i| unsafe {
            let v = [0.2, 0.3];
            (i.api.set_float64)(i.c, &lam, 1, v.as_ptr(), 2)
        },
        &["nValues = 2", "need 1 values"],
    );
    check(
        "NULL values",
        &|i| unsafe { (i.api.set_float64)(i.c, &lam, 1, ptr::null(), 1) },
        &["argument values is NULL but n = 1"],
    );
    check(
        "another type",
        &|i| unsafe {
            let mut x = [0i32];
            (i.api.get_int32)(i.c, &lam, 1, x.as_mut_ptr(), 1)
        },
        &[
            "unknown Int32 value reference",
            "biceps_long.lambda, a Float64 variable",
        ],
    );
    check(
        "Boolean vr as Float64",
        &|i| i.set_status(&[vr("isometric")], &[1.0]),
        &["isometric, a Boolean variable"],
    );
    check(
        "DoStep out pointer",
        &|i| unsafe {
            let (mut a, mut b, mut t) = (false, false, 0.0);
            (i.api.do_step)(
                i.c,
                0.0,
                0.01,
                true,
                &mut a,
                &mut b,
                ptr::null_mut(),
                &mut t,
            )
        },
        &["argument earlyReturn is NULL"],
    );
    check(
        "h",
        &|i| i.step(0.0, -0.01).status,
        &["communicationStepSize = -0.01 must be positive and finite"],
    );
    check(
        "communication point",
        &|i| i.step(0.5, 0.01).status,
        &["currentCommunicationPoint = 0.5 differs from the current time 0"],
    );
    // Zero-length arrays are fine, and so are types without variables then.
    let inst = Inst3::new("empty");
    inst.start(0.0, None);
    unsafe {
        assert_eq!(
            (inst.api.get_float64)(inst.c, ptr::null(), 0, ptr::null_mut(), 0),
            OK
        );
        assert_eq!(
            (inst.api.set_int64)(inst.c, ptr::null(), 0, ptr::null(), 0),
            OK
        );
        assert_eq!(
            (inst.api.get_string)(inst.c, ptr::null(), 0, ptr::null_mut(), 0),
            OK
        );
        let mut b = [true];
        let iso = vr("isometric");
        assert_eq!(
            (inst.api.get_boolean)(inst.c, &iso, 1, b.as_mut_ptr(), 1),
            OK
        );
        assert_eq!(b, [false]);
    }
    inst.step_ok(0.0, 0.01);
}

#[test]
fn what_a_co_simulation_fmu_does_not_support_is_refused_with_the_reason() {
    let api = api();
    // Model Exchange and Scheduled Execution: NULL, and the logger hears why.
    let env = Box::<Env>::default();
    let name = CString::new("me").unwrap();
    let token = token();
    let envp = &*env as *const Env as *mut std::ffi::c_void;
    let me = unsafe {
        (api.instantiate_me)(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            envp,
            None,
        )
    };
    assert!(me.is_null());
    let se = unsafe {
        (api.instantiate_se)(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            envp,
            None,
            ptr::null(),
            ptr::null(),
            ptr::null(),
        )
    };
    assert!(se.is_null());
    // With a logger:
    let inst = Inst3::new("logger-source");
    let me = unsafe {
        (api.instantiate_me)(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            &*inst.env as *const Env as *mut std::ffi::c_void,
            Some(log_target()),
        )
    };
    assert!(me.is_null());
    assert!(inst.logged(&[
        "fmi3InstantiateModelExchange",
        "Model Exchange is not supported"
    ]));

    let vr0 = [vr("hand.x")];
    type Probe = Box<dyn Fn(&Inst3) -> Status>;
    let cases: Vec<(&str, Probe)> = vec![
        (
            "Model Exchange",
            Box::new(|i| unsafe { (i.api.enter_continuous_time_mode)(i.c) }),
        ),
        (
            "Model Exchange",
            Box::new(|i| unsafe { (i.api.set_time)(i.c, 0.0) }),
        ),
        (
            "Model Exchange",
            Box::new(|i| unsafe { (i.api.get_continuous_states)(i.c, ptr::null_mut(), 0) }),
        ),
        (
            "Model Exchange",
            Box::new(move |i| unsafe {
                let mut n = 0;
                (i.api.get_number_of_continuous_states)(i.c, &mut n)
            }),
        ),
        (
            "Model Exchange",
            Box::new(move |i| unsafe {
                let (mut a, mut b) = (false, false);
                (i.api.completed_integrator_step)(i.c, true, &mut a, &mut b)
            }),
        ),
        (
            "no clocks",
            Box::new(move |i| unsafe {
                let mut t = [0.0];
                let mut q = [0];
                (i.api.get_interval_decimal)(i.c, vr0.as_ptr(), 1, t.as_mut_ptr(), q.as_mut_ptr())
            }),
        ),
        (
            "no clocks",
            Box::new(move |i| unsafe {
                let t = [0.0];
                (i.api.set_shift_decimal)(i.c, vr0.as_ptr(), 1, t.as_ptr())
            }),
        ),
        (
            "structural parameters",
            Box::new(|i| unsafe { (i.api.enter_configuration_mode)(i.c) }),
        ),
        (
            "structural parameters",
            Box::new(|i| unsafe { (i.api.exit_configuration_mode)(i.c) }),
        ),
        (
            "providesDirectionalDerivatives = false",
            Box::new(move |i| unsafe {
                let s = [1.0];
                let mut o = [0.0];
                (i.api.get_directional_derivative)(
                    i.c,
                    vr0.as_ptr(),
                    1,
                    vr0.as_ptr(),
                    1,
                    s.as_ptr(),
                    1,
                    o.as_mut_ptr(),
                    1,
                )
            }),
        ),
        (
            "providesAdjointDerivatives = false",
            Box::new(move |i| unsafe {
                let s = [1.0];
                let mut o = [0.0];
                (i.api.get_adjoint_derivative)(
                    i.c,
                    vr0.as_ptr(),
                    1,
                    vr0.as_ptr(),
                    1,
                    s.as_ptr(),
                    1,
                    o.as_mut_ptr(),
                    1,
                )
            }),
        ),
        (
            "providesPerElementDependencies = false",
            Box::new(move |i| unsafe {
                let mut n = 0;
                (i.api.get_number_of_variable_dependencies)(i.c, vr0[0], &mut n)
            }),
        ),
        (
            "providesEvaluateDiscreteStates = false",
            Box::new(|i| unsafe { (i.api.evaluate_discrete_states)(i.c) }),
        ),
        (
            "Scheduled Execution",
            Box::new(|i| unsafe { (i.api.activate_model_partition)(i.c, 0, 0.0) }),
        ),
        (
            "maxOutputDerivativeOrder = 0",
            Box::new(move |i| unsafe {
                let o = [1];
                let mut v = [0.0];
                (i.api.get_output_derivatives)(i.c, vr0.as_ptr(), 1, o.as_ptr(), v.as_mut_ptr(), 1)
            }),
        ),
        (
            "the FMU has no Int32 variables",
            Box::new(move |i| unsafe {
                let mut v = [0];
                (i.api.get_int32)(i.c, vr0.as_ptr(), 1, v.as_mut_ptr(), 1)
            }),
        ),
        (
            "the FMU has no Binary variables",
            Box::new(move |i| unsafe {
                let s = [0usize];
                let b = [ptr::null()];
                (i.api.set_binary)(i.c, vr0.as_ptr(), 1, s.as_ptr(), b.as_ptr(), 1)
            }),
        ),
        (
            "the FMU has no Clock variables",
            Box::new(move |i| unsafe {
                let mut c = [false];
                (i.api.get_clock)(i.c, vr0.as_ptr(), 1, c.as_mut_ptr())
            }),
        ),
    ];
    for (why, call) in &cases {
        let inst = Inst3::new("unsupported");
        inst.start(0.0, None);
        assert_eq!(call(&inst), ERROR, "{why}");
        assert!(inst.logged(&[why]), "{why}: {:?}", inst.messages());
        assert!(inst.is_terminated(), "{why}");
    }
    // Output derivatives of nothing: a legal no-op.
    let inst = Inst3::new("no-derivatives");
    inst.start(0.0, None);
    let st = unsafe {
        (inst.api.get_output_derivatives)(inst.c, ptr::null(), 0, ptr::null(), ptr::null_mut(), 0)
    };
    assert_eq!(st, OK);
}

/// The logger of the support module, as a function pointer.
fn log_target() -> LogFn {
    unsafe extern "C" fn forward(
        env: *mut std::ffi::c_void,
        status: Status,
        category: *const c_char,
        message: *const c_char,
    ) {
        let env = &*(env as *const Env);
        let text = |p: *const c_char| std::ffi::CStr::from_ptr(p).to_string_lossy().into_owned();
        env.messages
            .lock()
            .unwrap()
            .push((status, text(category), text(message)));
    }
    forward
}

#[test]
fn instantiation_checks_name_token_and_intermediate_variables() {
    let refused = |o: Options, name: &str| Inst3::try_with(name, o).err();
    let why = refused(Options::default(), " ").expect("a blank name is refused");
    assert!(why.contains("instanceName"), "{why}");
    let why = refused(
        Options {
            required: vec![99_999],
            handler: Some(Box::new(|_, _| None)),
            ..Options::default()
        },
        "x",
    )
    .expect("an unknown vr is refused");
    assert!(why.contains("unknown value reference 99999"), "{why}");
    let why = refused(
        Options {
            required: vec![vr("cocontraction")],
            handler: Some(Box::new(|_, _| None)),
            ..Options::default()
        },
        "x",
    )
    .expect("a parameter is refused");
    assert!(
        why.contains("cocontraction") && why.contains("intermediateUpdate"),
        "{why}"
    );
    // A wrong token.
    let env = Box::<Env>::default();
    let name = CString::new("x").unwrap();
    let bad = CString::new("{not-it}").unwrap();
    let c = unsafe {
        (api().instantiate_cs)(
            name.as_ptr(),
            bad.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            &*env as *const Env as *mut std::ffi::c_void,
            Some(log_target()),
            None,
        )
    };
    assert!(c.is_null());
    let m = env.messages.lock().unwrap();
    assert!(
        m.iter()
            .any(|m| m.2.contains("instantiationToken \"{not-it}\"")),
        "{m:?}"
    );
}

/// λ steps at 0.5 s and 3.5 s (as in the FMI 2.0 state tests).
fn drive(inst: &Inst3, k: usize) {
    let mut lam = lambda_arm::variables::default_inputs().lambda;
    if k >= 50 {
        lam[0] -= 0.008;
        lam[1] += 0.008;
    }
    if k >= 350 {
        lam[2] -= 0.006;
        lam[3] += 0.006;
    }
    inst.set(&lambda_vrs(), &lam);
}

fn run_scheduled(inst: &Inst3, k0: usize, n: usize, h: f64) -> Vec<Vec<f64>> {
    let outs = output_vrs();
    let mut t = inst.get(&[vr("time")])[0];
    let mut rows = Vec::new();
    for k in k0..k0 + n {
        drive(inst, k);
        t = inst.step_ok(t, h);
        rows.push(inst.get(&outs));
    }
    rows
}

#[test]
fn get_set_and_serialize_continue_bit_identically() {
    let h = 0.01;
    let a = Inst3::new("states-a");
    a.start(0.0, None);
    run_scheduled(&a, 0, 200, h);
    let saved = a.get_state();
    let bytes = a.serialize(saved);
    assert_eq!(&bytes[..8], b"LARMFMU3");
    let first = run_scheduled(&a, 200, 300, h);
    a.set_state(saved);
    assert!((a.get(&[vr("time")])[0] - 2.0).abs() < 1e-9);
    let again = run_scheduled(&a, 200, 300, h);
    assert_eq!(bits(&first), bits(&again), "fmi3GetFMUState/SetFMUState");
    // Into a fresh instance right after instantiation.
    let b = Inst3::new("states-b");
    let state = b.deserialize(&bytes).expect("deserialize");
    b.set_state(state);
    let fresh = run_scheduled(&b, 200, 300, h);
    assert_eq!(bits(&first), bits(&fresh), "serialize/deserialize");
    b.free_state(state);
    a.free_state(saved);
    // An FMI 2.0 state is not an FMI 3.0 one: refused, nothing changed.
    let mut v2 = Instance::<LambdaArm>::new("v2", None, false, &fmi2::RULES);
    let part = SavedState::new(v2.save().unwrap(), &fmi2::RULES);
    let bytes2 = encode_state(&fmi2::RULES, &part);
    assert_eq!(&bytes2[..8], b"LARMFMU2");
    let c = Inst3::new("states-c");
    assert_eq!(c.deserialize(&bytes2), Err(ERROR));
    assert!(c.logged(&["the state was serialized through FMI 2.0, and this instance is FMI 3.0"]));
}

#[test]
fn a_diverging_step_is_discarded_and_undone() {
    let inst = Inst3::with(
        "diverge",
        Options {
            logging_on: true,
            ..Options::default()
        },
    );
    inst.start(0.0, None);
    let mut t = 0.0;
    for _ in 0..10 {
        t = inst.step_ok(t, 0.01);
    }
    let outs = output_vrs();
    let before = inst.get(&outs);
    // Every threshold at zero: forces far beyond anything physical.
    inst.set(&lambda_vrs(), &[0.0; 6]);
    let s = inst.step(t, 1.0);
    assert_eq!(s.status, DISCARD, "{}", inst.last_message());
    assert!(
        inst.logged(&["fmi3DoStep", "diverged", "undone"]),
        "{:?}",
        inst.messages()
    );
    // The same state as before the call: time, outputs, the inputs set.
    assert_eq!(inst.get(&[vr("time")])[0], t);
    assert_eq!(inst.get(&lambda_vrs()), vec![0.0; 6]);
    // With the thresholds back, the outputs are those of before the step,
    // bit for bit, and the run goes on from there.
    inst.set(
        &lambda_vrs(),
        &lambda_arm::variables::default_inputs().lambda,
    );
    assert_eq!(bits(&[inst.get(&outs)]), bits(&[before]));
    inst.step_ok(t, 0.01);
}

/// An undone step leaves the instance as it was before the step: the
/// simulator equal to a copy made then (and serialized the same), the
/// inputs as set, the time; through fmi3DoStep's one advance and through
/// intermediate updates' advance per internal step with inputs set in
/// between. The simulator's mark lasts one step only.
#[test]
fn an_undone_step_leaves_the_instance_as_before_it() {
    use lambda_arm::fmi::Status;
    let bytes_of = |sim: &lambda_arm::model::Simulator| {
        let mut out = Vec::new();
        sim.serialize(&mut out);
        out
    };
    let force = [vr("hand.external_force.x"), vr("hand.external_force.y")];
    // A hand force that swings the arm ever faster until the step diverges
    // (growing at each internal step's end with intermediate updates).
    let pulling = |k: u64| [0.0, 2000.0 + 10.0 * k as f64];
    for updates in [false, true] {
        let mut a = Instance::<LambdaArm>::new("undo", None, false, &lambda_arm::fmi3::RULES);
        assert_eq!(a.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(a.enter_initialization_mode(), Status::Ok);
        assert_eq!(a.exit_initialization_mode(), Status::Ok);
        let mut t = 0.0;
        for _ in 0..10 {
            assert_eq!(a.do_step(t, 0.01), Status::Ok);
            t = a.time();
        }
        assert!(
            !a.simulator().unwrap().is_marked(),
            "a kept step's mark goes"
        );
        assert_eq!(a.set_real(&force, &pulling(0)), Status::Ok);
        let (sim, inputs) = (a.simulator().unwrap().clone(), a.inputs());
        let status = if updates {
            let plan = a.begin_step(t, 5.0).unwrap();
            let mut result = Ok(());
            let mut k = 0;
            while k < plan.internal_steps && result.is_ok() {
                let from = a.inputs();
                assert_eq!(a.set_real(&force, &pulling(k + 1)), Status::Ok);
                result = a.advance_internal_step(&from, plan.end_of(k));
                k += 1;
            }
            assert!(result.is_err(), "the pull never diverged");
            assert!(k > 10, "diverged in internal step {k} already");
            a.end_step(result, plan)
        } else {
            a.do_step(t, 5.0)
        };
        assert_eq!(status, Status::Discard, "updates: {updates}");
        assert_eq!((a.time(), a.last_successful_time()), (t, t));
        assert_eq!(a.inputs(), inputs);
        let undone = a.simulator().unwrap();
        assert_eq!(*undone, sim, "updates: {updates}");
        assert_eq!(bytes_of(undone), bytes_of(&sim), "updates: {updates}");
        assert!(!undone.is_marked());
    }
}

/// A whole step that diverges is taken back to its own start, not to what
/// a planned step abandoned before it (an intermediate update that failed)
/// kept: the inputs are the ones set for it.
#[test]
fn an_undone_step_ignores_an_abandoned_steps_start() {
    use lambda_arm::fmi::Status;
    let force = [vr("hand.external_force.x"), vr("hand.external_force.y")];
    let mut a = Instance::<LambdaArm>::new("undo", None, false, &lambda_arm::fmi3::RULES);
    assert_eq!(a.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(a.enter_initialization_mode(), Status::Ok);
    assert_eq!(a.exit_initialization_mode(), Status::Ok);
    assert_eq!(a.do_step(0.0, 0.01), Status::Ok);
    let t = a.time();
    let _abandoned = a.begin_step(t, 0.01).unwrap();
    assert_eq!(a.set_real(&force, &[0.0, 2000.0]), Status::Ok);
    let (sim, inputs) = (a.simulator().unwrap().clone(), a.inputs());
    assert_eq!(a.do_step(t, 5.0), Status::Discard);
    assert_eq!(a.inputs(), inputs);
    assert_eq!(*a.simulator().unwrap(), sim);
}

#[test]
fn event_mode_is_entered_only_when_the_master_uses_it() {
    let inst = Inst3::with(
        "events",
        Options {
            event_mode_used: true,
            ..Options::default()
        },
    );
    inst.start(0.0, None);
    // After initialization: Event Mode; stepping needs Step Mode first.
    let mut flags = [true; 5];
    let mut next = 1.0;
    let update = |inst: &Inst3, flags: &mut [bool; 5], next: &mut f64| {
        let [a, b, c, d, e] = flags;
        unsafe { (inst.api.update_discrete_states)(inst.c, a, b, c, d, e, next) }
    };
    inst.ok(
        update(&inst, &mut flags, &mut next),
        "fmi3UpdateDiscreteStates",
    );
    assert_eq!(
        flags, [false; 5],
        "no discrete update, no termination, no time event"
    );
    inst.ok(
        unsafe { (inst.api.enter_step_mode)(inst.c) },
        "fmi3EnterStepMode",
    );
    let t = inst.step_ok(0.0, 0.01);
    // A discrete input change at a communication point, in Event Mode.
    inst.ok(
        unsafe { (inst.api.enter_event_mode)(inst.c) },
        "fmi3EnterEventMode",
    );
    inst.set(&[vr("biceps_long.lambda")], &[0.25]);
    let state = inst.get_state();
    inst.ok(
        update(&inst, &mut flags, &mut next),
        "fmi3UpdateDiscreteStates",
    );
    inst.ok(
        unsafe { (inst.api.enter_step_mode)(inst.c) },
        "fmi3EnterStepMode",
    );
    inst.step_ok(t, 0.01);
    // A state taken in Event Mode needs an instance that uses Event Mode.
    let bytes = inst.serialize(state);
    let plain = Inst3::new("plain");
    let s = plain.deserialize(&bytes).expect("deserialize");
    assert_eq!(unsafe { (plain.api.set_fmu_state)(plain.c, s) }, ERROR);
    assert!(plain.logged(&["eventModeUsed = false"]));
    inst.free_state(state);
}

#[test]
fn intermediate_updates_follow_the_protocol_and_allow_an_early_return() {
    let lam = vr("biceps_long.lambda");
    let hand = vr("hand.x");
    let inst = Inst3::with(
        "updates",
        Options {
            early_return_allowed: true,
            required: vec![lam, hand],
            handler: Some(Box::new(move |i, u| {
                if u.set_requested {
                    i.set(&[lam], &[0.26 - 0.01 * u.time]);
                }
                if u.get_allowed {
                    assert!(i.get(&[hand])[0].is_finite());
                }
                None
            })),
            ..Options::default()
        },
    );
    inst.start(0.0, None);
    // 10 ms in default internal steps (1 ms: 10 of them), each asked for
    // its end input, then reported finished.
    let dt = lambda_arm::model::Parameters::default().integration_step;
    let n = (0.01 / dt).round() as usize;
    inst.step_ok(0.0, 0.01);
    let ups = inst.env.updates.lock().unwrap().clone();
    assert_eq!(ups.len(), 2 * n, "{ups:?}");
    for (k, pair) in ups.chunks(2).enumerate() {
        let end = (k + 1) as f64 * dt;
        assert!((pair[0].time - end).abs() < 1e-15 && pair[1].time == pair[0].time);
        assert!(pair[0].set_requested && !pair[0].get_allowed && !pair[0].step_finished);
        assert!(!pair[1].set_requested && pair[1].get_allowed && pair[1].step_finished);
        assert!(!pair[0].can_return_early);
        assert_eq!(
            pair[1].can_return_early,
            k + 1 < n,
            "the last internal step ends the step"
        );
    }
    // The input holds the last value the master gave.
    assert!((inst.get(&[lam])[0] - (0.26 - 0.01 * 0.01)).abs() < 1e-15);

    // Early return at the second internal step.
    let inst = Inst3::with(
        "early",
        Options {
            early_return_allowed: true,
            required: vec![hand],
            handler: Some(Box::new(|_, u| {
                (u.step_finished && u.time > 0.003 && u.can_return_early).then_some(u.time)
            })),
            ..Options::default()
        },
    );
    inst.start(0.0, None);
    let s = inst.step(0.0, 0.01);
    inst.ok(s.status, "fmi3DoStep");
    assert!(s.early_return);
    assert!((s.last_successful_time - 0.004).abs() < 1e-15, "{s:?}");
    assert!((inst.get(&[vr("time")])[0] - 0.004).abs() < 1e-15);
    // The next step starts where it returned.
    let s = inst.step(s.last_successful_time, 0.001);
    inst.ok(s.status, "fmi3DoStep");

    // Without earlyReturnAllowed, a request is ignored.
    let inst = Inst3::with(
        "no-early",
        Options {
            required: vec![hand],
            handler: Some(Box::new(|_, u| Some(u.time))),
            ..Options::default()
        },
    );
    inst.start(0.0, None);
    assert!((inst.step_ok(0.0, 0.01) - 0.01).abs() < 1e-15);
}

#[test]
fn intermediate_update_access_is_limited_to_the_listed_variables() {
    let lam = vr("biceps_long.lambda");
    let cases: Vec<(&str, Vec<u32>, Handler)> = vec![
        (
            "deltoid.lambda cannot be set during this intermediate update: it is not among the requiredIntermediateVariables",
            vec![lam],
            Box::new(|i, u| {
                if u.set_requested {
                    let _ = i.set_status(&[vr("deltoid.lambda")], &[0.13]);
                }
                None
            }),
        ),
        (
            "hand.x cannot be read during this intermediate update: this update does not allow reading",
            vec![lam, vr("hand.x")],
            Box::new(|i, u| {
                if u.set_requested {
                    let _ = i.try_get(&[vr("hand.x")]);
                }
                None
            }),
        ),
        (
            "fmi3Reset: illegal call sequence (state Intermediate Update Mode)",
            vec![lam],
            Box::new(|i, _| {
                let _ = i.reset();
                None
            }),
        ),
    ];
    for (want, required, handler) in cases {
        let inst = Inst3::with(
            "access",
            Options {
                required,
                handler: Some(handler),
                ..Options::default()
            },
        );
        inst.start(0.0, None);
        let s = inst.step(0.0, 0.01);
        assert_eq!(s.status, ERROR, "{want}");
        assert!(inst.logged(&[want]), "{want}: {:?}", inst.messages());
        assert!(inst.logged(&["fmi3DoStep: a call during the intermediate update failed"]));
        assert!(inst.is_terminated());
    }
}

#[test]
fn logging_follows_logging_on_and_escapes_only_hash() {
    // Without loggingOn: errors only (a Discard is not logged).
    let quiet = Inst3::new("quiet");
    quiet.start(0.0, None);
    quiet.set(&lambda_vrs(), &[0.0; 6]);
    assert_eq!(quiet.step(0.0, 1.0).status, DISCARD);
    assert!(quiet.messages().is_empty(), "{:?}", quiet.messages());
    let cat = CString::new("50%#1#").unwrap();
    let cats = [cat.as_ptr()];
    let s = unsafe { (quiet.api.set_debug_logging)(quiet.c, true, 1, cats.as_ptr()) };
    assert_eq!(s, ERROR);
    let m = quiet.messages();
    assert_eq!(m.len(), 1, "{m:?}");
    assert_eq!(m[0].0, ERROR);
    assert_eq!(m[0].1, "logStatusError");
    assert!(m[0].2.contains("\"50%##1##\""), "{:?}", m[0].2);
    // Errors are logged even after switching every category off.
    let inst = Inst3::new("off");
    unsafe { (inst.api.set_debug_logging)(inst.c, false, 0, ptr::null()) };
    assert_eq!(inst.step(0.0, 0.01).status, ERROR);
    assert!(inst.logged(&["fmi3DoStep: illegal call sequence"]));
}

/// Issue 18's FMI 3.0 reproduction: after one 0.01 s step, byte 307 of the
/// serialized state (the exponent of biceps_short's shoulder origin
/// distance, 0.25 m) set from 0x3f to 0x77 was accepted by
/// fmi3DeserializeFMUState and fmi3SetFMUState, and biceps_short.length =
/// NaN was reported with fmi3OK, before and after the next step. Now
/// fmi3DeserializeFMUState answers fmi3Error with a message (the checksum;
/// with the checksum made to match, the parameter's range). The simulation
/// is untouched: a saved state brings the instance back (fmi3Error leaves
/// it in Terminated, as every fmi3Error does) and it steps on.
#[test]
fn the_issue_18_reproduction_is_refused_at_deserialize() {
    let a = Inst3::new("issue-18");
    a.start(0.0, None);
    a.step_ok(0.0, 0.01);
    let saved = a.get_state();
    let bytes = a.serialize(saved);
    assert_eq!(bytes.len(), 2365, "the issue's 2361 bytes and the checksum");
    assert_eq!(bytes[307], 0x3f);
    let mut bad = bytes.clone();
    bad[307] = 0x77;
    assert_eq!(a.deserialize(&bad), Err(ERROR));
    assert!(a.logged(&["fmi3DeserializeFMUState", "checksum mismatch"]));
    lambda_arm::fmi::serialize::reseal(&mut bad);
    assert_eq!(a.deserialize(&bad), Err(ERROR));
    assert!(
        a.logged(&[
            "fmi3DeserializeFMUState",
            "invalid state: parameter biceps_short.shoulder.origin_distance = 1.32",
            "e269 is outside its declared range [0.001, 1]"
        ]),
        "{}",
        a.last_message()
    );
    assert!(a.is_terminated());
    a.set_state(saved);
    assert_eq!(a.step_ok(0.01, 0.01), 0.02);
    let out = a.get(&output_vrs());
    assert!(out.iter().all(|x| x.is_finite()));
    a.free_state(saved);
}
