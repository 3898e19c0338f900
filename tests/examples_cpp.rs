//! examples/cpp/controller.cpp, built with `c++ -std=c++17 -Wall -Wextra
//! -Werror`, run against the packaged FMU: the controller must reach every
//! target within 2 cm, the perturbed hand must come back within 1 mm, and an
//! illegal call must surface as fmi_error carrying the FMU's message.

mod examples_support;

use std::process::Command;

use examples_support::*;

/// Parses "error X mm" from each "target N" line.
pub fn target_errors_mm(stdout: &str) -> Vec<f64> {
    stdout
        .lines()
        .filter(|l| l.starts_with("target "))
        .map(|l| {
            let a = l.find("error ").expect("error field") + 6;
            let b = a + l[a..].find(" mm").unwrap();
            l[a..b].parse().unwrap()
        })
        .collect()
}

/// Parses "... after 5.0 s X mm from equilibrium".
pub fn return_error_mm(stdout: &str) -> f64 {
    let l = stdout
        .lines()
        .find(|l| l.starts_with("perturb:"))
        .expect("perturb line");
    let b = l.find(" mm from equilibrium").unwrap();
    let a = l[..b].rfind(' ').unwrap() + 1;
    l[a..b].parse().unwrap()
}

#[test]
fn cpp_controller_reaches_every_target_and_recovers_from_a_push() {
    let dir = unzipped_fmu("cpp-controller");
    let work = dir.parent().unwrap().to_path_buf();
    let exe = compile_cpp(&["examples/cpp/controller.cpp"], &work.join("controller"));
    let out = run(Command::new(&exe).arg(&dir));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}\n{stderr}");
    assert!(out.status.success(), "controller failed ({})", out.status);
    let errors = target_errors_mm(&stdout);
    assert_eq!(errors.len(), 4, "four targets");
    for (i, e) in errors.iter().enumerate() {
        assert!(*e <= 20.0, "target {} missed by {e} mm", i + 1);
    }
    let back = return_error_mm(&stdout);
    assert!(
        back <= 1.0,
        "hand {back} mm away from its equilibrium after the push"
    );
    assert!(stdout.contains("illegal call: caught fmi_error: fmi2DoStep returned fmi2Error: fmi2DoStep: illegal call sequence"), "{stdout}");
    assert!(stdout.contains("controller: OK"));
}
