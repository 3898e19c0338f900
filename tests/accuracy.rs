//! The default internal step is accurate to 0.1 mm of hand position over a
//! 10 s ellipse, against a run with a 10× finer step.

mod common;

use lambda_arm::model::Parameters;

#[test]
fn default_step_is_accurate_to_a_tenth_of_a_millimetre() {
    let p = Parameters::default();
    let mut fine = p.clone();
    fine.integration_step = p.integration_step / 10.0;
    let h = 0.001_f64.max(p.integration_step);
    let coarse_run = common::run_ellipse(&p, 0.8, 10.0, h);
    let fine_run = common::run_ellipse(&fine, 0.8, 10.0, h);
    // The arm really traced the ellipse (several cm of motion).
    let xs: Vec<f64> = fine_run.iter().map(|h| h[0]).collect();
    let span =
        xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(span > 0.05, "hand x spans {span} m");
    let err = common::max_distance(&coarse_run, &fine_run);
    println!("max hand difference, default step vs 10x finer: {err:.3e} m");
    assert!(err < 1e-4, "hand differs by {err} m");
}
