//! Several instances in one process: alternately in one thread, on two
//! threads, and 8 instances on 4 threads all give the results of each
//! instance run alone (no shared mutable state in the FMU).

mod fmi_support;

use fmi_support::*;
use host::{Instance, Status};

const STEPS: usize = 150;
const H: f64 = 0.01;

/// Configuration `i`: its own λ offsets and external force.
fn configure(inst: &mut Instance<'_>, i: usize) {
    let mut lam = default_lambda();
    let d = 0.002 * (i as f64 + 1.0);
    lam[i % 6] -= d;
    lam[(i + 1) % 6] += d;
    inst.set_real(&lambda_vrs(), &lam).unwrap();
    inst.set_real(&[vr("hand.external_force.x")], &[i as f64 - 3.0])
        .unwrap();
}

fn start(i: usize) -> Instance<'static> {
    let mut inst = running(&format!("thread-config-{i}"));
    configure(&mut inst, i);
    inst
}

fn step(inst: &mut Instance<'_>, k: usize, outs: &[u32]) -> Vec<u64> {
    assert_eq!(inst.do_step(k as f64 * H, H).unwrap(), Status::Ok);
    inst.get_real(outs)
        .unwrap()
        .iter()
        .map(|x| x.to_bits())
        .collect()
}

fn alone(i: usize) -> Vec<Vec<u64>> {
    let outs = output_vrs();
    let mut inst = start(i);
    (0..STEPS).map(|k| step(&mut inst, k, &outs)).collect()
}

#[test]
fn two_instances_alternating_in_one_thread() {
    let (ref0, ref1) = (alone(0), alone(1));
    assert_ne!(ref0, ref1, "the two configurations must differ");
    let outs = output_vrs();
    let (mut a, mut b) = (start(0), start(1));
    let (mut ra, mut rb) = (Vec::new(), Vec::new());
    for k in 0..STEPS {
        ra.push(step(&mut a, k, &outs));
        rb.push(step(&mut b, k, &outs));
    }
    assert_eq!(ra, ref0);
    assert_eq!(rb, ref1);
}

#[test]
fn two_instances_on_two_threads() {
    let refs = [alone(0), alone(1)];
    let results: Vec<Vec<Vec<u64>>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2).map(|i| s.spawn(move || alone(i))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(results[0], refs[0]);
    assert_eq!(results[1], refs[1]);
}

#[test]
fn eight_instances_on_four_threads() {
    let refs: Vec<_> = (0..8).map(alone).collect();
    // Each thread steps two instances alternately; instances are created on
    // the main thread and moved to the workers (FMI allows any thread, one
    // at a time).
    let mut instances: Vec<Option<Instance<'static>>> = (0..8).map(|i| Some(start(i))).collect();
    let results: Vec<(usize, Vec<Vec<u64>>)> = std::thread::scope(|s| {
        let mut handles = Vec::new();
        for t in 0..4 {
            let mut a = instances[2 * t].take().unwrap();
            let mut b = instances[2 * t + 1].take().unwrap();
            handles.push(s.spawn(move || {
                let outs = output_vrs();
                let (mut ra, mut rb) = (Vec::new(), Vec::new());
                for k in 0..STEPS {
                    ra.push(step(&mut a, k, &outs));
                    rb.push(step(&mut b, k, &outs));
                }
                vec![(2 * t, ra), (2 * t + 1, rb)]
            }));
        }
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert_eq!(results.len(), 8);
    for (i, rows) in results {
        assert_eq!(rows, refs[i], "instance {i}");
    }
}
