//! Analytic checks of the fit: the harmonic ellipse (β = 1/3,
//! ln K = ln(ω (ab)^(1/3)) in cm), degenerate circles, α, and the drop rules.

mod common;

use common::{ellipse, ellipse_log_k};
use powerlaw::{
    alpha_scan, analyse, best_by_rho, fit, Differentiation, Error, Location, Options, Trajectory,
};
use std::f64::consts::PI;

const A: f64 = 0.10; // m: 20 cm major axis, as in the paper
const B: f64 = 0.05; // m: 10 cm minor axis
const HZ: f64 = 0.8;
const DT: f64 = 1e-3;
const T_END: f64 = 3.0;

fn check_ellipse(traj: &Trajectory, opts: &Options, label: &str, tol: f64) -> powerlaw::Fit {
    let f = fit(traj, opts).unwrap_or_else(|e| panic!("{label}: {e}"));
    let db = f.beta - 1.0 / 3.0;
    let dk = f.log_k - ellipse_log_k(A, B, HZ);
    eprintln!(
        "{label}: beta = {:.12} (error {db:.3e}), log K = {:.12} (error {dk:.3e}), rho = {:.12}, n = {}",
        f.beta, f.log_k, f.rho, f.n
    );
    assert!(db.abs() < tol, "{label}: beta error {db:e}");
    assert!(dk.abs() < tol, "{label}: log K error {dk:e}");
    assert!(f.rho > 0.9999, "{label}: rho {}", f.rho);
    assert_eq!(
        f.n + f.dropped_transient + f.dropped_edge + f.dropped_slow + f.dropped_inflection,
        f.n_total
    );
    f
}

#[test]
fn ellipse_from_exact_derivative_columns() {
    let traj = ellipse(A, B, HZ, DT, T_END, true);
    let f = check_ellipse(&traj, &Options::default(), "exact", 1e-3);
    // Exact derivatives: only rounding error remains.
    assert!((f.beta - 1.0 / 3.0).abs() < 1e-9);
    assert!((f.log_k - ellipse_log_k(A, B, HZ)).abs() < 1e-9);
    assert_eq!(f.derivatives, "exact velocity and acceleration");
    assert_eq!(f.dropped_edge, 0);
    // Default skip: the first 1.0 s (t = 0 .. 0.999 at 1 ms).
    assert_eq!(f.dropped_transient, 1000);
    assert_eq!(f.n, 2001);
    assert_eq!(f.units.speed, "cm/s");
}

#[test]
fn ellipse_from_positions_central_differences() {
    let traj = ellipse(A, B, HZ, DT, T_END, false);
    let opts = Options {
        differentiation: Differentiation::Central,
        ..Options::default()
    };
    let f = check_ellipse(&traj, &opts, "central", 1e-3);
    // Truncation error of the 3-point stencil is O((ω dt)^2) ~ 1e-5.
    assert!((f.beta - 1.0 / 3.0).abs() < 1e-4);
    assert!((f.log_k - ellipse_log_k(A, B, HZ)).abs() < 1e-4);
    // The last sample has no centred stencil.
    assert_eq!(f.dropped_edge, 1);
}

#[test]
fn exact_mode_falls_back_to_central_differences_without_columns() {
    let traj = ellipse(A, B, HZ, DT, T_END, false);
    let f = check_ellipse(&traj, &Options::default(), "exact->central", 1e-3);
    assert_eq!(f.derivatives, "central differences (no exact columns)");
}

#[test]
fn exact_velocity_only_differentiates_velocity() {
    let mut traj = ellipse(A, B, HZ, DT, T_END, true);
    traj.ax = None;
    traj.ay = None;
    let f = check_ellipse(&traj, &Options::default(), "exact v, central a", 1e-3);
    assert!(f
        .derivatives
        .starts_with("exact velocity, acceleration by central"));
}

#[test]
fn ellipse_from_positions_savitzky_golay() {
    let traj = ellipse(A, B, HZ, DT, T_END, false);
    let opts = Options {
        differentiation: Differentiation::SavitzkyGolay {
            window: 31,
            order: 4,
        },
        ..Options::default()
    };
    let f = check_ellipse(&traj, &opts, "savgol 31,4", 1e-3);
    assert!((f.beta - 1.0 / 3.0).abs() < 1e-4);
    assert!((f.log_k - ellipse_log_k(A, B, HZ)).abs() < 1e-4);
    assert_eq!(f.dropped_edge, 15); // the half window at the end
}

#[test]
fn ellipse_central_differences_on_nonuniform_time() {
    // Deterministic jitter of up to ±30 % of the step.
    let w = 2.0 * PI * HZ;
    let time: Vec<f64> = (0..3001)
        .map(|i| {
            let j = if i == 0 || i == 3000 {
                0.0
            } else {
                0.3 * (i as f64 * 1.7).sin()
            };
            (i as f64 + j) * DT
        })
        .collect();
    let traj = Trajectory::positions(
        time.clone(),
        time.iter().map(|t| A * (w * t).cos()).collect(),
        time.iter().map(|t| B * (w * t).sin()).collect(),
    );
    let opts = Options {
        differentiation: Differentiation::Central,
        ..Options::default()
    };
    check_ellipse(&traj, &opts, "central, nonuniform", 1e-3);

    // Savitzky–Golay refuses the same data, naming where the step changes.
    let sg = Options {
        differentiation: Differentiation::SavitzkyGolay {
            window: 21,
            order: 4,
        },
        ..Options::default()
    };
    match fit(&traj, &sg) {
        Err(e @ Error::NonUniformSampling { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("uniform sampling") && msg.contains("sample 1"),
                "{msg}"
            );
        }
        other => panic!("expected NonUniformSampling, got {other:?}"),
    }
}

#[test]
fn input_unit_scaling() {
    // The same ellipse given in cm with length_scale 1 fits identically.
    let m = ellipse(A, B, HZ, DT, T_END, true);
    let mut cm = m.clone();
    for v in [&mut cm.x, &mut cm.y] {
        v.iter_mut().for_each(|x| *x *= 100.0);
    }
    for v in [&mut cm.vx, &mut cm.vy, &mut cm.ax, &mut cm.ay]
        .into_iter()
        .flatten()
    {
        v.iter_mut().for_each(|x| *x *= 100.0);
    }
    let fm = fit(&m, &Options::default()).unwrap();
    let fc = fit(
        &cm,
        &Options {
            length_scale: 1.0,
            ..Options::default()
        },
    )
    .unwrap();
    assert!((fm.log_k - fc.log_k).abs() < 1e-12);
    assert!((fm.beta - fc.beta).abs() < 1e-12);
    // Without conversion (metres taken as cm) ln K is off by (1 - β) ln 100.
    let raw = fit(
        &m,
        &Options {
            length_scale: 1.0,
            ..Options::default()
        },
    )
    .unwrap();
    assert!((fm.log_k - raw.log_k - (2.0 / 3.0) * 100f64.ln()).abs() < 1e-9);
}

fn circle(exact: bool) -> Trajectory {
    // Constant-speed circle, 5 cm radius, 0.6 rev/s.
    ellipse(0.05, 0.05, 0.6, DT, T_END, exact)
}

fn assert_constant_curvature(r: Result<powerlaw::Fit, Error>, label: &str) {
    match r {
        Err(e @ Error::Degenerate(_)) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with("degenerate: curvature is constant, no power law can be fitted"),
                "{label}: {msg}"
            );
        }
        other => panic!("{label}: expected a degenerate error, got {other:?}"),
    }
}

#[test]
fn constant_speed_circle_is_degenerate() {
    assert_constant_curvature(fit(&circle(true), &Options::default()), "exact");
    assert_constant_curvature(fit(&circle(false), &Options::default()), "central");
    let sg = Options {
        differentiation: Differentiation::SavitzkyGolay {
            window: 21,
            order: 3,
        },
        ..Options::default()
    };
    assert_constant_curvature(fit(&circle(false), &sg), "savgol");
    // alpha_scan reports it too (no NaN entries).
    assert!(matches!(
        alpha_scan(&circle(true), &Options::default(), &[0.0, 0.01]),
        Err(Error::Degenerate(_))
    ));
}

#[test]
fn constant_speed_with_varying_curvature_is_degenerate() {
    // Unit speed, heading θ = sin t: curvature varies, speed does not, so the
    // slope is 0 and ρ would be 0/0.
    let n = 3001;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * DT).collect();
    let th: Vec<f64> = time.iter().map(|t| (3.0 * t).sin()).collect();
    let dth: Vec<f64> = time.iter().map(|t| 3.0 * (3.0 * t).cos() + 0.5).collect();
    let traj = Trajectory {
        x: vec![0.0; n],
        y: vec![0.0; n],
        vx: Some(th.iter().map(|a| a.cos()).collect()),
        vy: Some(th.iter().map(|a| a.sin()).collect()),
        ax: Some(th.iter().zip(&dth).map(|(a, d)| -d * a.sin()).collect()),
        ay: Some(th.iter().zip(&dth).map(|(a, d)| d * a.cos()).collect()),
        time,
    };
    let opts = Options {
        max_radius: 1e12,
        ..Options::default()
    };
    match fit(&traj, &opts) {
        Err(e @ Error::Degenerate(_)) => {
            assert!(e.to_string().contains("speed is constant"), "{e}")
        }
        other => panic!("expected degenerate, got {other:?}"),
    }
}

/// Independent computation of the α regression from the analytic V and R.
fn reference_fit(alpha: f64, t_from: f64) -> (f64, f64, f64) {
    let w = 2.0 * PI * HZ;
    let (a, b) = (A * 100.0, B * 100.0);
    let pts: Vec<(f64, f64)> = (0..=3000)
        .map(|i| i as f64 * DT)
        .filter(|&t| t >= t_from - 1e-12)
        .map(|t| {
            let v = w * ((a * (w * t).sin()).powi(2) + (b * (w * t).cos()).powi(2)).sqrt();
            let r = v.powi(3) / (a * b * w.powi(3));
            ((r / (1.0 + alpha * r)).ln(), v.ln())
        })
        .collect();
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let beta = sxy / sxx;
    (beta, my - beta * mx, sxy / (sxx * syy).sqrt())
}

#[test]
fn alpha_steepens_the_slope_and_lowers_rho_for_the_ellipse() {
    // The harmonic ellipse obeys ln V = ln K + ln R / 3 exactly; R* = R/(1+αR)
    // compresses large radii, so against ln R* the slope must rise above 1/3
    // and the fit can no longer be perfect.
    let traj = ellipse(A, B, HZ, DT, T_END, true);
    let alphas = [0.0, 0.01, 0.05];
    let fits = alpha_scan(&traj, &Options::default(), &alphas).unwrap();
    for pair in fits.windows(2) {
        assert!(pair[1].beta > pair[0].beta + 1e-3, "{pair:?}");
        assert!(pair[1].rho < pair[0].rho, "{pair:?}");
    }
    assert!((fits[0].rho - 1.0).abs() < 1e-12);
    assert!(fits[2].rho < 0.9999);
    // Same numbers as an independent regression on the analytic V and R.
    for f in &fits {
        let (beta, log_k, rho) = reference_fit(f.alpha, 1.0);
        eprintln!(
            "alpha {}: beta {:.6} (ref {beta:.6}), log K {:.6} (ref {log_k:.6}), rho {:.6}",
            f.alpha, f.beta, f.log_k, f.rho
        );
        assert!((f.beta - beta).abs() < 1e-8);
        assert!((f.log_k - log_k).abs() < 1e-8);
        assert!((f.rho - rho).abs() < 1e-8);
    }
    // fit() with opts.alpha agrees with the scan, and α = 0 is the best α here.
    let single = fit(
        &traj,
        &Options {
            alpha: 0.05,
            ..Options::default()
        },
    )
    .unwrap();
    assert_eq!(single, fits[2]);
    assert_eq!(best_by_rho(&fits).unwrap().alpha, 0.0);
}

#[test]
fn alpha_scan_finds_the_alpha_of_a_synthetic_law() {
    // Build a trajectory that obeys V = K R*^(1/3) exactly for α0 = 0.02 1/cm:
    // the scan must peak there. Speed profile along the harmonic ellipse's path:
    // keep the path (curvature per point) but set the speed from the law.
    let alpha0 = 0.02;
    let (a, b) = (A * 100.0, B * 100.0);
    let n = 4001;
    let mut time = Vec::with_capacity(n);
    let mut vx = Vec::new();
    let mut vy = Vec::new();
    let mut ax = Vec::new();
    let mut ay = Vec::new();
    // Parameter s (the ellipse angle) advances at ds/dt = V(s) / |dP/ds|.
    let speed = |s: f64| {
        let p = ((a * s.sin()).powi(2) + (b * s.cos()).powi(2)).sqrt();
        let r = p.powi(3) / (a * b);
        (2.0 * (r / (1.0 + alpha0 * r)).cbrt(), p)
    };
    let mut s = 0.0f64;
    let mut t = 0.0;
    let h = 1e-3;
    for _ in 0..n {
        let (v, p) = speed(s);
        let sd = v / p;
        // dP/ds and d²P/ds²
        let (xs, ys) = (-a * s.sin(), b * s.cos());
        let (xss, yss) = (-a * s.cos(), -b * s.sin());
        // s̈ from d/dt (v/p) by a small centred difference in s.
        let e = 1e-6;
        let g = |s: f64| {
            let (v, p) = speed(s);
            v / p
        };
        let sdd = (g(s + e) - g(s - e)) / (2.0 * e) * sd;
        time.push(t);
        vx.push(xs * sd / 100.0);
        vy.push(ys * sd / 100.0);
        ax.push((xss * sd * sd + xs * sdd) / 100.0);
        ay.push((yss * sd * sd + ys * sdd) / 100.0);
        // RK2 step of ds/dt = g(s).
        let k1 = g(s);
        let k2 = g(s + h * k1);
        s += h * (k1 + k2) / 2.0;
        t += h;
    }
    let traj = Trajectory {
        x: vec![0.0; n],
        y: vec![0.0; n],
        vx: Some(vx),
        vy: Some(vy),
        ax: Some(ax),
        ay: Some(ay),
        time,
    };
    let alphas: Vec<f64> = (0..=10).map(|i| i as f64 * 0.005).collect();
    let fits = alpha_scan(&traj, &Options::default(), &alphas).unwrap();
    let best = best_by_rho(&fits).unwrap();
    assert!(
        (best.alpha - alpha0).abs() < 1e-12,
        "best alpha {}",
        best.alpha
    );
    assert!((best.beta - 1.0 / 3.0).abs() < 1e-6, "beta {}", best.beta);
    assert!(
        (best.log_k - 2f64.ln()).abs() < 1e-6,
        "log K {}",
        best.log_k
    );
}

#[test]
fn figure_eight_drops_points_near_inflections() {
    // Lissajous figure eight x = a sin ωt, y = b sin 2ωt: two inflections per
    // cycle at the crossing, where R → ∞.
    let w = 2.0 * PI * 0.5;
    let time: Vec<f64> = (0..=4000).map(|i| i as f64 * DT).collect();
    let traj = Trajectory::positions(
        time.clone(),
        time.iter().map(|t| 0.1 * (w * t).sin()).collect(),
        time.iter().map(|t| 0.05 * (2.0 * w * t).sin()).collect(),
    );
    let opts = Options::default();
    let an = analyse(&traj, &opts).unwrap();
    let f = &an.fit;
    eprintln!("figure eight: {f:?}");
    assert!(f.dropped_inflection > 0);
    assert!(an.log_r_star.iter().all(|&x| x.exp() <= opts.max_radius));
    assert!(f.beta.is_finite() && f.rho.is_finite());
    // A tighter radius limit drops more points.
    let tight = fit(
        &traj,
        &Options {
            max_radius: 100.0,
            ..Options::default()
        },
    )
    .unwrap();
    assert!(tight.dropped_inflection > f.dropped_inflection);
    assert_eq!(
        tight.n + tight.dropped_inflection,
        f.n + f.dropped_inflection
    );
}

#[test]
fn stopping_points_are_dropped_as_slow() {
    // Ellipse traversed with angle θ = ωt − sin ωt: the hand stops (θ' = 0)
    // once per cycle, at t = k·T.
    let w = 2.0 * PI * 0.5;
    let time: Vec<f64> = (0..=6000).map(|i| i as f64 * DT).collect();
    let th = |t: f64| w * t - (w * t).sin();
    let traj = Trajectory::positions(
        time.clone(),
        time.iter().map(|&t| A * th(t).cos()).collect(),
        time.iter().map(|&t| B * th(t).sin()).collect(),
    );
    let f = fit(&traj, &Options::default()).unwrap();
    eprintln!("stopping ellipse: {f:?}");
    assert!(f.dropped_slow > 0);
    assert!(f.min_speed > 0.0);
    assert_eq!(
        f.n + f.dropped_transient + f.dropped_edge + f.dropped_slow + f.dropped_inflection,
        f.n_total
    );
}

#[test]
fn skip_controls_the_transient() {
    let traj = ellipse(A, B, HZ, DT, T_END, true);
    let f = fit(
        &traj,
        &Options {
            skip: 1.25,
            ..Options::default()
        },
    )
    .unwrap();
    assert_eq!(f.dropped_transient, 1250);
    let f0 = fit(
        &traj,
        &Options {
            skip: 0.0,
            ..Options::default()
        },
    )
    .unwrap();
    assert_eq!(f0.dropped_transient, 0);
    assert_eq!(f0.n, 3001);
}

#[test]
fn too_few_points_is_an_error() {
    let traj = ellipse(A, B, HZ, DT, 0.005, true);
    match fit(
        &traj,
        &Options {
            skip: 0.0,
            ..Options::default()
        },
    ) {
        Err(e @ Error::TooFewPoints { .. }) => {
            assert!(e.to_string().contains("too few points: 6"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    // Everything inside the transient.
    let traj = ellipse(A, B, HZ, DT, 0.9, true);
    let e = fit(&traj, &Options::default()).unwrap_err();
    assert!(e.to_string().contains("901 transient"), "{e}");
    // Fewer samples than a Savitzky–Golay window.
    let traj = ellipse(A, B, HZ, DT, 0.01, false);
    let sg = Options {
        differentiation: Differentiation::SavitzkyGolay {
            window: 31,
            order: 4,
        },
        ..Options::default()
    };
    assert!(matches!(
        fit(&traj, &sg),
        Err(Error::TooFewPoints { needed: 31, .. })
    ));
}

#[test]
fn non_finite_trajectory_values_are_rejected() {
    let mut traj = ellipse(A, B, HZ, DT, T_END, true);
    traj.vy.as_mut().unwrap()[7] = f64::NAN;
    match fit(&traj, &Options::default()) {
        Err(e @ Error::NonFinite { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("sample 7") && msg.contains("\"vy\""), "{msg}");
            if let Error::NonFinite { at, .. } = e {
                assert_eq!(
                    at,
                    Location::Sample {
                        index: 7,
                        time: Some(0.007)
                    }
                );
            }
        }
        other => panic!("{other:?}"),
    }
    let mut traj = ellipse(A, B, HZ, DT, T_END, false);
    traj.x[100] = f64::INFINITY;
    let e = fit(&traj, &Options::default()).unwrap_err();
    assert!(e.to_string().contains("\"x\""), "{e}");
}

#[test]
fn malformed_trajectories_are_rejected() {
    let mut traj = ellipse(A, B, HZ, DT, T_END, true);
    traj.ay.as_mut().unwrap().pop();
    let e = fit(&traj, &Options::default()).unwrap_err();
    assert!(
        matches!(e, Error::LengthMismatch { variable: "ay", .. }),
        "{e}"
    );

    let mut traj = ellipse(A, B, HZ, DT, T_END, true);
    traj.time[50] = traj.time[49];
    let e = fit(&traj, &Options::default()).unwrap_err();
    assert!(e.to_string().contains("sample 50"), "{e}");
}

#[test]
fn invalid_options_are_rejected() {
    let traj = ellipse(A, B, HZ, DT, T_END, true);
    for (opts, word) in [
        (
            Options {
                alpha: -0.1,
                ..Options::default()
            },
            "alpha",
        ),
        (
            Options {
                skip: f64::NAN,
                ..Options::default()
            },
            "skip",
        ),
        (
            Options {
                max_radius: 0.0,
                ..Options::default()
            },
            "max_radius",
        ),
        (
            Options {
                differentiation: Differentiation::SavitzkyGolay {
                    window: 20,
                    order: 4,
                },
                ..Options::default()
            },
            "window",
        ),
        (
            Options {
                differentiation: Differentiation::SavitzkyGolay {
                    window: 21,
                    order: 1,
                },
                ..Options::default()
            },
            "order",
        ),
    ] {
        let e = fit(&traj, &opts).unwrap_err();
        assert!(matches!(e, Error::InvalidOption(_)), "{e}");
        assert!(e.to_string().contains(word), "{e}");
    }
}

#[test]
fn force_options_use_newtons() {
    // An isometric force ellipse (N): no unit conversion, K in N units.
    let traj = ellipse(4.0, 2.0, 1.5, DT, T_END, true);
    let f = fit(&traj, &Options::force()).unwrap();
    let log_k = (2.0 * PI * 1.5 * (4.0f64 * 2.0).cbrt()).ln();
    assert!((f.beta - 1.0 / 3.0).abs() < 1e-9);
    assert!((f.log_k - log_k).abs() < 1e-9);
    assert_eq!(f.units.speed, "N/s");
    assert_eq!(f.units.radius, "N");
}
