//! Requests the plant cannot honour: λ = 0 for every muscle (forces of
//! ~1e11 N), and a communication step of 1e6 s with no stop time. Each must end
//! in fmi2Discard or fmi2Error with a clear message, within a bounded time,
//! with finite outputs, and leave a state from which the run can go on
//! (restored FMU state, or Reset) exactly as the reference does. Never NaN
//! outputs with fmi2OK.

mod examples_support;

use std::ffi::c_void;
use std::path::PathBuf;
use std::ptr;
use std::sync::mpsc;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use examples_support::*;
use lambda_arm::model::MUSCLE_NAMES;
use lambda_arm::variables::{self, Causality, VarType};

struct Fixture {
    dir: PathBuf,
    api: Api,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = unzipped_fmu("stiff");
        let api = Api::load(&dir.join("binaries/linux64/LambdaArm.so"));
        Fixture { dir, api }
    })
}

fn output_vrs() -> Vec<u32> {
    variables::table()
        .iter()
        .filter(|v| v.var_type == VarType::Real && v.causality == Causality::Output)
        .map(|v| v.value_reference)
        .collect()
}

fn lambda_vrs() -> Vec<u32> {
    MUSCLE_NAMES
        .iter()
        .map(|m| vr(&format!("{m}.lambda")))
        .collect()
}

fn assert_finite(inst: &Inst, when: &str) {
    let vrs = output_vrs();
    let y = inst.get(&vrs);
    for (v, x) in vrs.iter().zip(&y) {
        let name = &variables::find(VarType::Real, *v).unwrap().name;
        assert!(x.is_finite(), "{when}: {name} = {x}");
    }
}

fn reference_hand(t_end: f64, h: f64) -> Vec<[f64; 2]> {
    reference_ramp(t_end, h)
        .into_iter()
        .skip(1)
        .map(|(_, o)| o.hand)
        .collect()
}

#[test]
fn zero_lambda_ends_in_discard_with_a_message_and_the_state_restores() {
    let fx = fixture();
    let inst = Inst::new(&fx.api, &fx.dir, "zero-lambda");
    inst.start(None);
    let mut saved: *mut c_void = ptr::null_mut();
    unsafe {
        inst.ok(
            (fx.api.get_fmu_state)(inst.c, &mut saved),
            "fmi2GetFMUstate",
        )
    };

    let lam = lambda_vrs();
    inst.set(&lam, &[0.0; 6]);
    let h = 0.001;
    let mut t = 0.0;
    let mut status = OK;
    let mut ok_steps = 0;
    for _ in 0..1000 {
        status = inst.step(t, h);
        if status != OK {
            break;
        }
        ok_steps += 1;
        assert_finite(&inst, &format!("after an fmi2OK step to t = {}", t + h));
        t += h;
    }
    let message = inst.sink.last();
    println!(
        "λ = 0: {} after {ok_steps} OK steps; FMU said: {message}",
        status_name(status)
    );
    assert!(
        status == DISCARD || status == ERROR,
        "λ = 0 for 1 s gave {}",
        status_name(status)
    );
    assert!(
        message.contains("fmi2DoStep") && message.contains("diverged"),
        "unclear message: {message}"
    );
    unsafe {
        let mut last = f64::NAN;
        inst.ok(
            (fx.api.get_real_status)(inst.c, 2, &mut last),
            "fmi2GetRealStatus(fmi2LastSuccessfulTime)",
        );
        assert!(
            last.is_finite() && last <= t + h + 1e-12,
            "last successful time {last}"
        );
        let mut terminated = 0;
        inst.ok(
            (fx.api.get_boolean_status)(inst.c, 3, &mut terminated),
            "fmi2GetBooleanStatus(fmi2Terminated)",
        );
        println!("last successful time {last} s, terminated flag {terminated}");
    }
    if status == DISCARD {
        // stepFailed: outputs of the last good state are readable and finite.
        assert_finite(&inst, "after fmi2Discard");
        // Another step is refused.
        assert_eq!(inst.step(t, h), ERROR, "fmi2DoStep in stepFailed");
    }
    // Restore the state from before the λ change: the run goes on exactly as
    // the reference.
    unsafe { inst.ok((fx.api.set_fmu_state)(inst.c, saved), "fmi2SetFMUstate") };
    let got = ramp_run(&inst, 0.5, 0.001);
    assert_eq!(
        got,
        reference_hand(0.5, 0.001),
        "run after restoring the state"
    );
    // And Reset works as well.
    unsafe {
        inst.ok(
            (fx.api.free_fmu_state)(inst.c, &mut saved),
            "fmi2FreeFMUstate",
        );
        inst.ok((fx.api.reset)(inst.c), "fmi2Reset");
    }
    inst.start(None);
    assert_eq!(
        ramp_run(&inst, 0.5, 0.001),
        reference_hand(0.5, 0.001),
        "run after Reset"
    );
}

/// Runs one DoStep on another thread; gives up after `limit` (the instance is
/// then leaked, the thread left running: it cannot be stopped).
fn step_with_deadline(
    fx: &'static Fixture,
    name: &str,
    h: f64,
    limit: Duration,
) -> Option<(Status, String, Duration, Inst<'static>)> {
    let inst = Inst::new(&fx.api, &fx.dir, name);
    inst.start(None);
    let (tx, rx) = mpsc::channel();
    struct Send(Inst<'static>);
    unsafe impl std::marker::Send for Send {}
    let boxed = Send(inst);
    std::thread::spawn(move || {
        let b = boxed;
        let t0 = Instant::now();
        let s = b.0.step(0.0, h);
        let _ = tx.send((s, t0.elapsed(), b));
    });
    match rx.recv_timeout(limit) {
        Ok((s, took, b)) => {
            let msg = b.0.sink.last();
            Some((s, msg, took, b.0))
        }
        Err(_) => None,
    }
}

#[test]
fn huge_step_without_stop_time_is_refused_quickly() {
    let fx = fixture();
    for h in [1e6, 1e300] {
        // (It used to integrate every internal step of the interval: hours.)
        let r = step_with_deadline(fx, "huge-step", h, Duration::from_secs(30));
        let Some((s, msg, took, inst)) = r else {
            panic!(
                "fmi2DoStep(h = {h:e}) with no stop time did not return within 30 s \
                 (it integrates every internal step of the whole interval)"
            );
        };
        println!(
            "h = {h:e}: {} after {took:?}; FMU said: {msg}",
            status_name(s)
        );
        if s == OK {
            assert_finite(&inst, "after an fmi2OK huge step");
        } else {
            assert!(s == DISCARD || s == ERROR, "h = {h:e}: {}", status_name(s));
            assert!(msg.contains("fmi2DoStep"), "unclear message: {msg}");
        }
        // Whatever happened, Reset and a normal run give the reference.
        unsafe { inst.ok((fx.api.reset)(inst.c), "fmi2Reset") };
        inst.start(None);
        assert_eq!(ramp_run(&inst, 0.2, 0.001), reference_hand(0.2, 0.001));
    }
}

#[test]
fn huge_step_past_a_stop_time_is_an_error_and_the_instance_goes_on() {
    let fx = fixture();
    let inst = Inst::new(&fx.api, &fx.dir, "huge-step-stop");
    inst.start(Some(10.0));
    let s = inst.step(0.0, 1e6);
    let msg = inst.sink.last();
    println!("h = 1e6 with stop time 10 s: {}; {msg}", status_name(s));
    assert_eq!(s, ERROR);
    assert!(msg.contains("stop time"), "{msg}");
    // The refused step changed nothing: the run goes on from t = 0.
    assert_eq!(ramp_run(&inst, 0.2, 0.001), reference_hand(0.2, 0.001));
}
