//! Model parameters from the command line: `--set NAME=VALUE` (any FMU
//! parameter by its FMI name, repeatable) and the `--cocontraction`
//! shorthand, checked the way the FMU checks them (its range, in its own
//! words), so that a plan and the plant it drives use the same parameters.

use crate::MinimumChange;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use lambda_arm::fmi::{table, Model};
use lambda_arm::model::params::InvalidParameter;
use lambda_arm::model::Parameters;
use lambda_arm::variables::parse_setting;
use lambda_arm::LambdaArm;

/// The `--rule` value parser of `plan` and `reproduce`: lambda, force or
/// torque, listed in help and errors.
pub fn rule_parser() -> impl TypedValueParser<Value = MinimumChange> {
    PossibleValuesParser::new(MinimumChange::ALL.map(|r| r.name()))
        .map(|s| s.parse::<MinimumChange>().expect("a listed rule"))
}

/// A parameter a tool sets itself, with the reason a user may not.
pub type Reserved = (&'static str, &'static str);

/// What `plan` fixes itself: the start posture is the first via point's.
pub const PLAN_RESERVED: [Reserved; 2] = [
    (
        "initial.shoulder.angle",
        "the plan starts at its first via point's posture (printed by --json)",
    ),
    (
        "initial.elbow.angle",
        "the plan starts at its first via point's posture (printed by --json)",
    ),
];

/// The parameters given by `settings` (`NAME=VALUE` texts) and an optional
/// `--cocontraction` value, on top of the defaults. Errors name the
/// argument: an unknown name gets the closest valid names, an out-of-range
/// value the FMU's range, a name given twice or reserved by the tool is
/// refused, and the result must pass [`Parameters::validate`].
pub fn parameters_from_settings(
    settings: &[String],
    cocontraction: Option<f64>,
    reserved: &[Reserved],
) -> Result<Parameters, String> {
    let shorthand: Vec<(String, f64, String)> = cocontraction
        .map(|c| ("cocontraction".into(), c, format!("--cocontraction {c}")))
        .into_iter()
        .collect();
    model_parameters_from_settings::<LambdaArm>(settings, &shorthand, reserved, |p| p.validate())
}

/// [`parameters_from_settings`] for any model `M` (its own table's names and
/// ranges): `shorthand` holds settings given by other options, as
/// (name, value, the option as typed); `validate` checks the combination.
pub fn model_parameters_from_settings<M: Model>(
    settings: &[String],
    shorthand: &[(String, f64, String)],
    reserved: &[Reserved],
    validate: impl Fn(&M::Params) -> Result<(), InvalidParameter>,
) -> Result<M::Params, String> {
    let mut given: Vec<(String, f64, String)> = shorthand.to_vec();
    for text in settings {
        let (name, value) = parse_setting(text).map_err(|e| format!("--set {text}: {e}"))?;
        given.push((name, value, format!("--set {text}")));
    }
    let mut p = M::default_params();
    for (k, (name, value, arg)) in given.iter().enumerate() {
        if let Some((_, why)) = reserved.iter().find(|(n, _)| n == name) {
            return Err(format!("{arg}: `{name}` cannot be set here: {why}"));
        }
        if let Some((_, _, first)) = given[..k].iter().find(|(n, ..)| n == name) {
            return Err(format!("{arg}: `{name}` is already set by {first}"));
        }
        table::set_parameter_by_name::<M>(&mut p, name, *value)
            .map_err(|e| format!("{arg}: {e}"))?;
    }
    validate(&p).map_err(|e| {
        let culprit = given
            .iter()
            .find(|(n, ..)| *n == e.name)
            .map_or_else(|| "the parameters".to_string(), |(.., arg)| arg.clone());
        format!("{culprit}: {e}")
    })?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn settings_and_the_shorthand_apply_and_are_checked() {
        let p =
            parameters_from_settings(&set(&["muscle.reflex_delay=0.04"]), Some(0.02), &[]).unwrap();
        assert_eq!(p.law.reflex_delay, 0.04);
        assert_eq!(p.cocontraction, 0.02);
        let e = parameters_from_settings(&set(&["muscle.reflex_dealy=0.04"]), None, &[]);
        assert!(e
            .unwrap_err()
            .starts_with("--set muscle.reflex_dealy=0.04: unknown parameter"),);
        let e = parameters_from_settings(&[], Some(5.0), &[]).unwrap_err();
        assert_eq!(
            e,
            "--cocontraction 5: cocontraction = 5 is outside its range [0, 0.1]"
        );
        let e = parameters_from_settings(&set(&["cocontraction=0.02"]), Some(0.01), &[]);
        assert_eq!(
            e.unwrap_err(),
            "--set cocontraction=0.02: `cocontraction` is already set by --cocontraction 0.01"
        );
        let e = parameters_from_settings(&set(&["initial.elbow.angle=1"]), None, &PLAN_RESERVED);
        assert!(e.unwrap_err().contains("cannot be set here"));
        let e = parameters_from_settings(&set(&["muscle.reflex_delay=0.0005"]), None, &[]);
        assert_eq!(
            e.unwrap_err(),
            "--set muscle.reflex_delay=0.0005: muscle.reflex_delay = 0.0005: \
             must be zero or at least integration.step"
        );
        let e = parameters_from_settings(&set(&["muscle.mu"]), None, &[]).unwrap_err();
        assert!(e.contains("is not NAME=VALUE"), "{e}");
    }

    #[test]
    fn another_models_settings_use_its_own_table() {
        use lambda_arm::FlashArm;
        let check = |p: &lambda_arm::model::flash::Parameters| p.validate();
        let p = model_parameters_from_settings::<FlashArm>(
            &set(&["stiffness.elbow_elbow=20"]),
            &[],
            &[],
            check,
        )
        .unwrap();
        assert_eq!(p.stiffness[1][1], 20.0);
        let e =
            model_parameters_from_settings::<FlashArm>(&set(&["muscle.mu=0.05"]), &[], &[], check)
                .unwrap_err();
        assert!(
            e.starts_with("--set muscle.mu=0.05: unknown parameter"),
            "{e}"
        );
        let e = model_parameters_from_settings::<FlashArm>(
            &set(&["stiffness.shoulder_shoulder=1e6"]),
            &[],
            &[],
            check,
        )
        .unwrap_err();
        assert!(e.contains("outside its range [-10000, 10000]"), "{e}");
    }
}
