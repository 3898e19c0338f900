//! The default internal step is accurate to 0.1 mm of hand position over
//! 10 s ellipses at both of the paper's rates, against a run with a 10×
//! finer step, and the isometric hand force to 0.01 N at both isometric
//! rates (issue 9's bounds; docs/performance.md has the measured values).

mod common;

use lambda_arm::model::Parameters;

/// The default parameters and the same with a 10× finer internal step, and
/// the communication step (1 ms, as the reproduction; never shorter than the
/// internal step, so the default step itself is what is tested).
fn coarse_and_fine() -> (Parameters, Parameters, f64) {
    let p = Parameters::default();
    let mut fine = p.clone();
    fine.integration_step = p.integration_step / 10.0;
    let h = 0.001_f64.max(p.integration_step);
    (p, fine, h)
}

#[test]
fn default_step_is_accurate_to_a_tenth_of_a_millimetre() {
    let (p, fine, h) = coarse_and_fine();
    for rate in [0.6, 0.8] {
        let coarse_run = common::run_ellipse(&p, rate, 10.0, h);
        let fine_run = common::run_ellipse(&fine, rate, 10.0, h);
        // The arm really traced the ellipse (several cm of motion).
        let xs: Vec<f64> = fine_run.iter().map(|h| h[0]).collect();
        let span = xs.iter().cloned().fold(f64::MIN, f64::max)
            - xs.iter().cloned().fold(f64::MAX, f64::min);
        assert!(span > 0.05, "hand x spans {span} m at {rate} rev/s");
        let err = common::max_distance(&coarse_run, &fine_run);
        println!("{rate} rev/s: max hand difference, default step vs 10x finer: {err:.3e} m");
        assert!(err < 1e-4, "hand differs by {err} m at {rate} rev/s");
    }
}

#[test]
fn default_step_is_accurate_in_isometric_mode() {
    let (p, fine, h) = coarse_and_fine();
    for rate in [1.5, 2.0] {
        let coarse_run = common::run_isometric(&p, rate, 10.0, h);
        let fine_run = common::run_isometric(&fine, rate, 10.0, h);
        // The hand really pushed (several newtons).
        let largest = fine_run
            .iter()
            .map(|f| f[0].hypot(f[1]))
            .fold(0.0, f64::max);
        assert!(
            largest > 5.0,
            "largest hand force {largest} N at {rate} rev/s"
        );
        let err = common::max_distance(&coarse_run, &fine_run);
        println!("isometric {rate} rev/s: max hand force difference vs 10x finer: {err:.3e} N");
        // 0.01 N: 0.06 % of the force, and at the held arm's endpoint
        // stiffness (about 100 N/m: 15 N m/rad over a 0.4 m lever squared)
        // 0.1 mm of equivalent displacement, the free arm's bound.
        assert!(err < 1e-2, "hand force differs by {err} N at {rate} rev/s");
    }
}
