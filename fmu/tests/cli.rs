//! The `fmu` binary: builds the library, writes the archive where asked and
//! prints its path; refuses bad arguments.

use std::io::Read;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fmu"))
}

#[test]
fn writes_the_fmu_where_asked_and_prints_the_path() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fmu-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out_path = dir.join("nested").join("Arm.fmu");
    let out = bin().arg("--out").arg(&out_path).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        out_path.display().to_string()
    );
    let mut z = zip::ZipArchive::new(std::fs::File::open(&out_path).unwrap()).unwrap();
    let mut xml = String::new();
    z.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    assert_eq!(xml, fmu::model_description_xml());
    let mut so = Vec::new();
    z.by_name("binaries/linux64/LambdaArm.so")
        .unwrap()
        .read_to_end(&mut so)
        .unwrap();
    // A shared library exporting the FMI functions. (Not compared byte for
    // byte with target/release: in a shared working tree another build may
    // replace that file at any moment.)
    assert_eq!(&so[..4], b"\x7fELF");
    for sym in ["fmi2Instantiate", "fmi2DoStep", "fmi2SerializeFMUstate"] {
        assert!(
            so.windows(sym.len()).any(|w| w == sym.as_bytes()),
            "{sym} not in the packaged library"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn refuses_bad_arguments() {
    for args in [&["--bogus"][..], &["--out"][..], &["--profile", "fast"][..]] {
        let out = bin().args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("usage"));
    }
    let out = bin().arg("--help").output().unwrap();
    assert!(out.status.success());
}
