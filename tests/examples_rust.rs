//! examples/rust/closed_loop.rs (the `closed_loop_rust` example, built by
//! `cargo test` along with the tests) reaches every target within 2 cm.

mod examples_support;

use std::process::Command;

use examples_support::*;

#[test]
fn rust_closed_loop_example_reaches_every_target() {
    // target/<profile>/deps/<this test> -> target/<profile>/examples/
    let exe = std::env::current_exe()
        .unwrap()
        .parent()
        .and_then(|d| d.parent())
        .unwrap()
        .join("examples/closed_loop_rust");
    assert!(
        exe.is_file(),
        "{} is missing: cargo test builds it (cargo build --release --example closed_loop_rust)",
        exe.display()
    );
    let stdout = run_ok(Command::new(&exe).arg(fmu_path()));
    println!("{stdout}");
    let errors: Vec<f64> = stdout
        .lines()
        .filter(|l| l.starts_with("target "))
        .map(|l| {
            let a = l.find("error ").unwrap() + 6;
            let b = a + l[a..].find(" mm").unwrap();
            l[a..b].parse().unwrap()
        })
        .collect();
    assert_eq!(errors.len(), 4);
    assert!(errors.iter().all(|e| *e <= 20.0), "{errors:?}");
}
