//! An ellipse of equilibrium positions turned into λ ramps, shared by the
//! accuracy test and the benchmark (the full planner lives in `planner/`).

#![allow(dead_code)]

use lambda_arm::model::arm::inverse_kinematics;
use lambda_arm::model::statics::{equilibrium_lambda, nearest_equilibrium_lambda};
use lambda_arm::model::{InputRates, Inputs, Parameters, Simulator, MUSCLE_COUNT};

/// λ via points of a harmonically traced ellipse (centre, semi-axes in m),
/// `n` per cycle, each the equilibrium set nearest to the previous one.
pub fn ellipse_lambdas(
    p: &Parameters,
    centre: [f64; 2],
    semi: [f64; 2],
    n: usize,
) -> Vec<[f64; MUSCLE_COUNT]> {
    let mut out: Vec<[f64; MUSCLE_COUNT]> = Vec::new();
    for k in 0..n {
        let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let h = [centre[0] + semi[0] * a.cos(), centre[1] + semi[1] * a.sin()];
        let q = inverse_kinematics(p, h).expect("ellipse in reach");
        let l = match out.last() {
            None => equilibrium_lambda(p, q),
            Some(prev) => nearest_equilibrium_lambda(p, q, prev),
        };
        out.push(l.expect("equilibrium"));
    }
    out
}

/// Runs `duration` s of the ellipse at `rate_hz`, λ ramping linearly between
/// via points through input rates, with communication step `h`. Returns the
/// hand positions at every communication point.
pub fn run_ellipse(p: &Parameters, rate_hz: f64, duration: f64, h: f64) -> Vec<[f64; 2]> {
    let centre = [-0.20, 0.35];
    let via = ellipse_lambdas(p, centre, [0.10, 0.05], 36);
    let period = 1.0 / rate_hz;
    let seg = period / via.len() as f64;
    let mut params = p.clone();
    params.initial_angles = inverse_kinematics(p, [centre[0] + 0.10, centre[1]]).unwrap();
    let lambda_at = |t: f64| {
        let k = (t / seg).floor();
        let f = t / seg - k;
        let i = k as usize % via.len();
        let j = (i + 1) % via.len();
        let mut l = [0.0; MUSCLE_COUNT];
        let mut r = [0.0; MUSCLE_COUNT];
        for m in 0..MUSCLE_COUNT {
            l[m] = via[i][m] + f * (via[j][m] - via[i][m]);
            r[m] = (via[j][m] - via[i][m]) / seg;
        }
        (l, r)
    };
    let mut sim = Simulator::new(
        &params,
        &Inputs {
            lambda: via[0],
            hand_force: [0.0; 2],
        },
        0.0,
    )
    .unwrap();
    let steps = (duration / h).round() as usize;
    let mut hand = Vec::with_capacity(steps + 1);
    hand.push(sim.outputs().hand);
    for k in 0..steps {
        let t = k as f64 * h;
        // Ramps are sampled at the step start; a step that straddles a via
        // point keeps the previous ramp (as a master with input derivatives).
        let (l, r) = lambda_at(t);
        sim.set_inputs(&Inputs {
            lambda: l,
            hand_force: [0.0; 2],
        });
        sim.set_input_rates(&InputRates {
            lambda: r,
            hand_force: [0.0; 2],
        });
        sim.advance(h).unwrap();
        hand.push(sim.outputs().hand);
    }
    hand
}

/// Largest distance between two hand paths sampled at the same times.
pub fn max_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
        .fold(0.0, f64::max)
}
