//! Every parameter at the ends of its declared range (1e200 where it has no
//! upper bound, -1e200 where it has no lower one): initialization and a short
//! run either refuse with fmi2Error/fmi2Discard, or every Real they report
//! with fmi2OK is finite. Never NaN with fmi2OK.

mod examples_support;

use examples_support::*;
use lambda_arm::variables::{self, Causality, VarType};

#[test]
fn extreme_parameters_never_give_nan_with_ok() {
    let dir = unzipped_fmu("params");
    let api = Api::load(&dir.join("binaries/linux64/LambdaArm.so"));
    let reals: Vec<&variables::Variable> = variables::table()
        .iter()
        .filter(|v| v.var_type == VarType::Real)
        .collect();
    let mut problems = Vec::new();
    let mut refused = 0;
    let mut ran = 0;
    for p in variables::table()
        .iter()
        .filter(|v| v.var_type == VarType::Real && v.causality == Causality::Parameter)
    {
        for x in [p.min.unwrap_or(-1e200), p.max.unwrap_or(1e200)] {
            let inst = Inst::new(&api, &dir, "extreme");
            let s = unsafe { (api.set_real)(inst.c, &p.value_reference, 1, &x) };
            if s != OK {
                refused += 1;
                continue;
            }
            unsafe {
                (api.setup_experiment)(inst.c, 0, 0.0, 0.0, 0, 0.0);
                (api.enter_initialization_mode)(inst.c);
            }
            let mut check = |when: &str| {
                for v in &reals {
                    let mut y = 0.0;
                    let s = unsafe { (api.get_real)(inst.c, &v.value_reference, 1, &mut y) };
                    if s == OK && !y.is_finite() {
                        problems.push(format!(
                            "{} = {x:e}: {when}: {} = {y} with fmi2OK",
                            p.name, v.name
                        ));
                    }
                }
            };
            check("initializationMode");
            if unsafe { (api.exit_initialization_mode)(inst.c) } != OK {
                refused += 1;
                continue;
            }
            let mut t = 0.0;
            for _ in 0..10 {
                if inst.step(t, 0.001) != OK {
                    break;
                }
                t += 0.001;
            }
            ran += 1;
            check("after stepping");
        }
    }
    println!("{refused} extreme values refused, {ran} ran");
    for p in &problems {
        println!("{p}");
    }
    assert!(
        problems.is_empty(),
        "{} NaN/inf values reported with fmi2OK (first: {})",
        problems.len(),
        problems[0]
    );
}
