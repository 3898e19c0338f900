//! Many instances stepped concurrently on several threads
//! (examples/c/threads.c, pthreads) give bit-identical results to the same
//! instances stepped one at a time.

mod examples_support;

use std::process::Command;

use examples_support::*;

#[test]
fn concurrent_instances_match_sequential_ones() {
    let dir = unzipped_fmu("threads");
    let work = dir.parent().unwrap().to_path_buf();
    let exe = compile_c(&["examples/c/threads.c"], &work.join("threads"), &[]);
    for (threads, per) in [("4", "4"), ("8", "2"), ("2", "16")] {
        let stdout = run_ok(Command::new(&exe).arg(&dir).args([threads, per, "1500"]));
        println!("{stdout}");
        assert!(stdout.contains(" 0 of "), "{stdout}");
    }
}
