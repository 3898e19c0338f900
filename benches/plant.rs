//! Cost of the plant: one internal step and one simulated second, in
//! nanoseconds and as a multiple of real time, and the accuracy of the default
//! step. Run with `cargo bench -p lambda-arm --bench plant`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Instant;

use lambda_arm::model::{Parameters, Simulator};
use lambda_arm::variables::default_inputs;

/// CPU time this thread has run, in seconds (Linux schedstat, ns resolution):
/// unlike wall time it does not count time the scheduler gave to others.
fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Medians of several timings of `f`: (wall seconds, CPU seconds).
fn median_seconds(repeats: usize, mut f: impl FnMut()) -> (f64, f64) {
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    for _ in 0..repeats {
        let c0 = thread_cpu_seconds();
        let start = Instant::now();
        f();
        wall.push(start.elapsed().as_secs_f64());
        cpu.push(match (c0, thread_cpu_seconds()) {
            (Some(a), Some(b)) => b - a,
            _ => f64::NAN,
        });
    }
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (wall[repeats / 2], cpu[repeats / 2])
}

fn report(what: &str, seconds: (f64, f64), per: f64, simulated: f64) {
    let (wall, cpu) = (seconds.0 / per, seconds.1 / per);
    print!(
        "{what}: {:9.0} ns wall, {:9.0} ns CPU",
        wall * 1e9,
        cpu * 1e9
    );
    if simulated > 0.0 {
        print!(
            " = {:.0}x real time (wall), {:.0}x (CPU)",
            simulated / wall,
            simulated / cpu
        );
    }
    println!();
}

fn main() {
    let p = Parameters::default();
    let dt = p.integration_step;
    println!("lambda-arm plant benchmark (one instance, one thread)");
    println!("default internal step: {} ms", dt * 1e3);

    // Held posture, stepped one internal step per call: the pure integrator.
    let steps = 20_000;
    let held = median_seconds(7, || {
        let mut sim = Simulator::new(&p, &default_inputs(), 0.0).unwrap();
        for _ in 0..steps {
            sim.advance(dt).unwrap();
        }
        black_box(sim.outputs());
    });
    report("one internal step (held posture)", held, steps as f64, 0.0);
    report(
        "one simulated second (held posture, integrator only)",
        held,
        steps as f64 * dt,
        1.0,
    );

    // A 10 s ellipse through input ramps at a 1 ms communication step, with
    // the outputs read at every step as a master would.
    let ellipse = median_seconds(5, || {
        black_box(common::run_ellipse(&p, 0.8, 10.0, 0.001));
    });
    report(
        "one simulated second (10 s ellipse, 1 ms communication step, ramps set and outputs read each step)",
        ellipse,
        10.0,
        1.0,
    );

    // Accuracy of the default step and of coarser ones against 10x finer.
    println!("accuracy over a 10 s ellipse (0.8 rev/s), max hand difference vs a 10x finer step:");
    for step in [dt, 2.0 * dt, 5.0 * dt] {
        let mut coarse = p.clone();
        coarse.integration_step = step;
        let mut fine = p.clone();
        fine.integration_step = step / 10.0;
        let h = 0.001_f64.max(step);
        let a = common::run_ellipse(&coarse, 0.8, 10.0, h);
        let b = common::run_ellipse(&fine, 0.8, 10.0, h);
        println!(
            "  step {:4.1} ms: {:.2e} m",
            step * 1e3,
            common::max_distance(&a, &b)
        );
    }
}
