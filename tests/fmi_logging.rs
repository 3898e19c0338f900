//! Logging: printf escapes, categories, loggingOn, fmi2SetDebugLogging.

mod fmi_support;

use fmi_support::*;
use host::Status;

#[test]
fn percent_and_hash_are_escaped() {
    let mut inst = running("escape");
    let e = inst
        .set_debug_logging(true, &["50%#r1#"])
        .expect_err("an unknown category is an error");
    let m = e.messages().last().expect("a message").clone();
    assert_eq!(m.status, Status::Error);
    assert_eq!(m.category, "logStatusError");
    assert!(m.raw.contains("\"50%%##r1##\""), "raw message: {:?}", m.raw);
    assert!(
        m.message.contains("\"50%#r1#\""),
        "unescaped: {:?}",
        m.message
    );
    // No single % or # is left in any raw message.
    for m in inst.messages() {
        let stripped = m.raw.replace("%%", "").replace("##", "");
        assert!(
            !stripped.contains('%') && !stripped.contains('#'),
            "{:?}",
            m.raw
        );
    }
}

#[test]
fn unknown_categories_are_named_and_change_nothing() {
    let mut inst = running("unknown-cat");
    let e = inst
        .set_debug_logging(false, &["logStatusError", "logNoSuchThing"])
        .unwrap_err();
    assert!(error_text(&e).contains("logNoSuchThing"), "{e}");
    // logStatusError is still on: the next error is logged.
    inst.clear_messages();
    assert!(inst.do_step(5.0, 0.01).is_err());
    assert!(logged(&inst, &["currentCommunicationPoint"]));
}

#[test]
fn a_disabled_category_logs_nothing() {
    let mut inst = running("categories");
    inst.set_debug_logging(false, &["logStatusError"]).unwrap();
    inst.clear_messages();
    let e = inst.do_step(5.0, 0.01).unwrap_err();
    assert_eq!(e.status(), Some(Status::Error));
    assert!(inst.messages().is_empty(), "{:?}", inst.messages());
    // Events are still on.
    inst.set_debug_logging(true, &["logStatusError"]).unwrap();
    assert!(inst.do_step(5.0, 0.01).is_err());
    assert!(logged(&inst, &["currentCommunicationPoint = 5"]));
    // Everything off, then logAll on: errors are logged again.
    inst.set_debug_logging(false, &[]).unwrap();
    inst.clear_messages();
    assert!(inst.do_step(5.0, 0.01).is_err());
    inst.terminate().unwrap();
    inst.reset().unwrap();
    assert!(inst.messages().is_empty(), "{:?}", inst.messages());
    inst.set_debug_logging(true, &["logAll"]).unwrap();
    assert!(inst.do_step(5.0, 0.01).is_err());
    assert!(logged(&inst, &["fmi2DoStep", "illegal call sequence"]));
    // logEvents only: no error messages, but events.
    inst.set_debug_logging(false, &[]).unwrap();
    inst.set_debug_logging(true, &["logEvents"]).unwrap();
    inst.clear_messages();
    assert!(inst.do_step(5.0, 0.01).is_err());
    inst.enter_initialization_mode().unwrap();
    let msgs = inst.messages();
    assert!(msgs.iter().all(|m| m.category == "logEvents"), "{msgs:?}");
    assert!(
        msgs.iter()
            .any(|m| m.message.contains("initialization mode")),
        "{msgs:?}"
    );
}

#[test]
fn logging_off_at_instantiation_still_reports_errors_but_no_events() {
    let mut inst = fmu().instantiate("quiet", false).unwrap();
    // A master that instantiates quietly still learns why a call failed.
    assert!(inst.do_step(0.0, 0.01).is_err());
    assert!(logged(&inst, &["fmi2DoStep", "illegal call sequence"]));
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    assert!(inst.do_step(0.0, 0.01).is_ok());
    assert!(
        inst.messages().iter().all(|m| m.category != "logEvents"),
        "{:?}",
        inst.messages()
    );
    // Errors can still be switched off explicitly.
    inst.set_debug_logging(false, &["logStatusError"]).unwrap();
    let before = inst.messages().len();
    assert!(inst
        .set_real(&[vr("pectoralis.lambda")], &[f64::NAN])
        .is_err());
    assert_eq!(inst.messages().len(), before, "{:?}", inst.messages());
    inst.set_debug_logging(true, &[]).unwrap();
    assert!(inst
        .set_real(&[vr("pectoralis.lambda")], &[f64::NAN])
        .is_err());
    assert!(logged(&inst, &["pectoralis.lambda = NaN"]));
}

#[test]
fn the_xml_lists_the_fmus_log_categories() {
    let xml: Vec<String> = fmu().model_description().log_categories.clone();
    let ours: Vec<String> = lambda_arm::fmi::LOG_CATEGORIES
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    assert_eq!(xml, ours);
    // Each of them is accepted by fmi2SetDebugLogging.
    let mut inst = running("all-cats");
    for c in &ours {
        inst.set_debug_logging(true, &[c]).unwrap();
    }
}
