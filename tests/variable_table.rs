//! The FMI variable table checked against rules written out here: unit
//! exponents derived from the unit names, value references that identify one
//! variable each, declared parameter ranges that contain the defaults and
//! are enforced, and input start values that hold the default posture.

use lambda_arm::model::{Parameters, Simulator};
use lambda_arm::variables::{self, Causality, VarType, Variable};

/// Exponents (kg, m, s, rad) of a unit name such as `N.m.s/rad`, `m/s2` or
/// `1/m`: factors joined by `.`, an optional `/` before the denominator, a
/// trailing digit a power; N = kg m s⁻².
fn exponents(name: &str) -> [i32; 4] {
    let mut e = [0; 4];
    let (num, den) = name.split_once('/').unwrap_or((name, ""));
    for (part, sign) in [(num, 1), (den, -1)] {
        for factor in part.split('.').filter(|f| !f.is_empty() && *f != "1") {
            let (base, power) = match factor.char_indices().last() {
                Some((i, c)) if c.is_ascii_digit() => {
                    (&factor[..i], c.to_digit(10).unwrap() as i32)
                }
                _ => (factor, 1),
            };
            let unit = match base {
                "kg" => [1, 0, 0, 0],
                "m" => [0, 1, 0, 0],
                "s" => [0, 0, 1, 0],
                "rad" => [0, 0, 0, 1],
                "N" => [1, 1, -2, 0],
                other => panic!("unit {name}: unknown factor {other}"),
            };
            for k in 0..4 {
                e[k] += sign * power * unit[k];
            }
        }
    }
    e
}

#[test]
fn unit_definitions_match_their_names() {
    assert_eq!(exponents("N.m.s/rad"), [1, 2, -1, -1]);
    assert_eq!(exponents("m/s2"), [0, 1, -2, 0]);
    for u in variables::UNITS {
        assert_eq!(
            [u.kg, u.m, u.s, u.rad],
            exponents(u.name),
            "unit {}: exponents (kg, m, s, rad)",
            u.name
        );
    }
    // Each variable's unit is among the declared ones.
    for v in variables::table() {
        if let Some(u) = v.unit {
            assert!(variables::UNITS.contains(&u), "{}: unit {}", v.name, u.name);
        }
    }
}

#[test]
fn value_references_identify_one_variable_each() {
    let table = variables::table();
    for (i, a) in table.iter().enumerate() {
        for b in &table[i + 1..] {
            assert!(
                !(a.var_type == b.var_type && a.value_reference == b.value_reference),
                "{} and {} share {:?} value reference {}",
                a.name,
                b.name,
                a.var_type,
                a.value_reference
            );
            assert_ne!(a.name, b.name, "two variables named {}", a.name);
        }
        let found = variables::find(a.var_type, a.value_reference);
        assert_eq!(
            found.map(|v| &v.name),
            Some(&a.name),
            "find({:?}, {})",
            a.var_type,
            a.value_reference
        );
        assert_eq!(
            variables::by_name(&a.name).map(|v| v.value_reference),
            Some(a.value_reference)
        );
    }
    let max_real = table
        .iter()
        .filter(|v| v.var_type == VarType::Real)
        .map(|v| v.value_reference)
        .max()
        .unwrap();
    assert!(variables::find(VarType::Boolean, max_real + 1000).is_none());
    assert!(variables::find(VarType::Real, u32::MAX).is_none());
}

fn real_parameters() -> impl Iterator<Item = &'static Variable> {
    variables::table()
        .iter()
        .filter(|v| v.causality == Causality::Parameter && v.var_type == VarType::Real)
}

#[test]
fn every_parameter_has_a_range_that_holds_its_default_and_is_enforced() {
    let defaults = Parameters::default();
    for v in real_parameters() {
        let (lo, hi) = match (v.min, v.max) {
            (Some(lo), Some(hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
            _ => panic!("{}: range {}", v.name, v.range_text()),
        };
        let d = v.start.expect("parameters have start values");
        assert!(
            (lo..=hi).contains(&d),
            "{}: default {d} outside [{lo}, {hi}]",
            v.name
        );
        if v.unit == Some(variables::RAD) && !v.name.starts_with("initial.") {
            // A direction or posture: any angle must be expressible.
            assert!(
                hi - lo >= 2.0 * std::f64::consts::PI - 1e-12,
                "{}: [{lo}, {hi}]",
                v.name
            );
        }
        for x in [lo, hi, 0.5 * (lo + hi)] {
            let mut p = defaults.clone();
            assert!(
                variables::set_parameter_by_name(&mut p, &v.name, x).is_ok(),
                "{} = {x}",
                v.name
            );
        }
        let span = hi - lo;
        for x in [lo - 1e-6 * span, hi + 1e-6 * span, f64::NAN, f64::INFINITY] {
            let mut p = defaults.clone();
            let e = variables::set_parameter_by_name(&mut p, &v.name, x);
            assert!(
                matches!(e, Err(variables::SettingError::OutOfRange { .. })),
                "{} = {x} accepted ({e:?})",
                v.name
            );
            assert_eq!(p, defaults, "{} = {x} changed the parameters", v.name);
        }
    }
}

#[test]
fn physical_quantities_cannot_be_set_negative() {
    // Lengths, masses, inertias, time constants, stiffnesses, force scales
    // and steps are positive or zero; signed quantities (angles,
    // velocities, positions, the f-v constants) may be negative.
    for v in real_parameters() {
        let signed = v.unit == Some(variables::RAD)
            || v.unit == Some(variables::RAD_PER_S)
            || v.name.starts_with("isometric.hand.")
            || v.name.starts_with("muscle.force_velocity.");
        if !signed {
            assert!(
                v.min.unwrap() >= 0.0,
                "{}: range {}",
                v.name,
                v.range_text()
            );
        }
    }
}

#[test]
fn input_start_values_hold_the_default_posture() {
    let p = Parameters::default();
    let u = variables::default_inputs();
    assert_eq!(u.hand_force, [0.0, 0.0]);
    for v in variables::table()
        .iter()
        .filter(|v| v.causality == Causality::Input)
    {
        assert_eq!(v.start, variables::input_value(&u, v.field), "{}", v.name);
    }
    // Activations near the co-contraction level, not the whole muscle.
    for (i, l) in u.lambda.iter().enumerate() {
        let a = p.muscles[i].rest_length - l;
        assert!(
            (0.0..0.05).contains(&a),
            "muscle {i}: λ {l} m, activation {a} m"
        );
    }
    let mut sim = Simulator::new(&p, &u, 0.0).unwrap();
    let q0 = sim.state().q;
    sim.advance(1.0).unwrap();
    let q = sim.state().q;
    assert!(
        (q[0] - q0[0]).abs() < 1e-9 && (q[1] - q0[1]).abs() < 1e-9,
        "the FMU left alone moves from {q0:?} to {q:?}"
    );
}

#[test]
fn posture_angles_are_signed_and_span_a_full_turn_either_way() {
    // The reference posture is a joint angle like any other: flexion and
    // extension are equally valid, so its range is symmetric about 0 and
    // reaches a full turn each way, [-2π, 2π].
    for jn in ["shoulder", "elbow"] {
        let name = format!("reference_posture.{jn}");
        let v = variables::by_name(&name).expect("reference posture parameter");
        let turn = 2.0 * std::f64::consts::PI;
        assert_eq!(
            (v.min, v.max),
            (Some(-turn), Some(turn)),
            "{name}: range {}",
            v.range_text()
        );
    }
}

#[test]
fn joint_angle_outputs_say_how_they_are_measured() {
    // docs/model.md: the shoulder angle from the +x axis, the elbow angle
    // relative to the upper arm (flexion positive).
    let description = |name: &str| &variables::by_name(name).expect(name).description;
    assert!(
        description("shoulder.angle").contains("+x axis"),
        "shoulder.angle: {}",
        description("shoulder.angle")
    );
    assert!(
        description("elbow.angle").contains("relative to the upper arm"),
        "elbow.angle: {}",
        description("elbow.angle")
    );
}

#[test]
fn a_misspelt_parameter_name_gets_the_right_suggestion() {
    let near = variables::closest_parameter_names("muscle.reflex_dealy", 3);
    assert_eq!(near.first(), Some(&"muscle.reflex_delay"), "{near:?}");
    assert!(near.len() <= 3, "{near:?}");
    assert!(near.iter().all(|n| variables::by_name(n).is_some()));
}
