//! 10,000 instantiate/step/free cycles in one process (examples/c/cycles.c):
//! the resident set size must not grow after warm-up.

mod examples_support;

use std::process::Command;

use examples_support::*;

/// Allowed RSS growth between cycle 1,000 and cycle 10,000 (KiB).
const MAX_GROWTH_KIB: u32 = 256;

#[test]
fn ten_thousand_instance_cycles_do_not_grow_the_rss() {
    let dir = unzipped_fmu("rss");
    let work = dir.parent().unwrap().to_path_buf();
    let exe = compile_c(&["examples/c/cycles.c"], &work.join("cycles"), &[]);
    let stdout =
        run_ok(
            Command::new(&exe)
                .arg(&dir)
                .args(["10000", "10", &MAX_GROWTH_KIB.to_string()]),
        );
    println!("{stdout}");
    assert!(stdout.contains("growth"), "{stdout}");
}

#[test]
fn the_rss_check_notices_a_leak() {
    // The same program with a 4 KiB leak per cycle must fail: the check bites.
    let dir = unzipped_fmu("rss-leak");
    let work = dir.parent().unwrap().to_path_buf();
    let exe = compile_c(
        &["examples/c/cycles.c"],
        &work.join("cycles-leaky"),
        &["-DCYCLES_INJECT_LEAK=4096"],
    );
    let out = run(Command::new(&exe)
        .arg(&dir)
        .args(["2000", "2", &MAX_GROWTH_KIB.to_string()]));
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert_eq!(out.status.code(), Some(1), "leak not noticed: {stdout}");
}
