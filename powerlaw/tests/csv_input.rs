//! CSV reading: fmpy's dialect and ours, and the error messages for bad files.

mod common;

use common::{ellipse, fmpy_csv, hand_columns, plain_csv, write};
use powerlaw::{fit, parse_csv, read_csv, Columns, Error, Options};

fn parse(text: &str) -> Result<powerlaw::Trajectory, Error> {
    parse_csv(text.as_bytes(), &Columns::hand())
}

fn err(text: &str) -> String {
    match parse(text) {
        Ok(t) => panic!("expected an error, read {} rows", t.len()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn fmpy_number_format_is_what_fmpy_writes() {
    assert_eq!(common::fmt_e16(1e-3), "1.0000000000000000e-03");
    assert_eq!(common::fmt_e16(-0.25), "-2.5000000000000000e-01");
    assert_eq!(common::fmt_e16(123.0), "1.2300000000000000e+02");
}

#[test]
fn fmpy_csv_reads_the_same_as_ours() {
    let traj = ellipse(0.10, 0.05, 0.8, 1e-3, 3.0, true);
    let cols = hand_columns(&traj);
    let fmpy = fmpy_csv(&cols);
    assert!(fmpy.starts_with("\"time\",\"hand.x\",\"hand.y\",\"hand.velocity.x\""));
    assert!(fmpy.contains("\n1.0000000000000000e-03,"));
    let ours = plain_csv(&cols);
    assert!(ours.starts_with("time,hand.x,hand.y,"));

    let p_fmpy = write("fmpy.csv", &fmpy);
    let p_ours = write("ours.csv", &ours);
    let a = read_csv(&p_fmpy, &Columns::hand()).unwrap();
    let b = read_csv(&p_ours, &Columns::hand()).unwrap();
    // Both dialects round-trip f64 exactly (17 significant digits vs shortest).
    assert_eq!(a, b);
    assert_eq!(a, traj);
    assert_eq!(
        fit(&a, &Options::default()).unwrap(),
        fit(&b, &Options::default()).unwrap()
    );
}

#[test]
fn exact_columns_are_optional_by_default() {
    let traj = ellipse(0.10, 0.05, 0.8, 1e-3, 0.1, false);
    let t = parse(&plain_csv(&hand_columns(&traj))).unwrap();
    assert!(t.vx.is_none() && t.ax.is_none());
    // Only one axis of a pair present: the pair is not used.
    let text = "time,hand.x,hand.y,hand.velocity.x\n0,1,2,3\n1,1,2,3\n";
    let t = parse(text).unwrap();
    assert!(t.vx.is_none() && t.vy.is_none());
    // Required when asked for.
    let cols = Columns {
        require_exact: true,
        ..Columns::hand()
    };
    let e = parse_csv(text.as_bytes(), &cols).unwrap_err().to_string();
    assert!(e.contains("missing column \"hand.velocity.y\""), "{e}");
}

#[test]
fn columns_can_be_renamed_and_others_ignored() {
    let text = "t,label,px,py\n0,start,1,2\n0.5,middle,3,4\n";
    let cols = Columns {
        time: "t".into(),
        ..Columns::positions("px", "py")
    };
    let t = parse_csv(text.as_bytes(), &cols).unwrap();
    assert_eq!(t.time, vec![0.0, 0.5]);
    assert_eq!(t.x, vec![1.0, 3.0]);
    assert_eq!(t.y, vec![2.0, 4.0]);
}

#[test]
fn blank_lines_whitespace_crlf_and_bom_are_tolerated() {
    let text =
        "\u{feff}\n  \n time , \"hand.x\" ,hand.y  \r\n0, 1.5 ,2\r\n\r\n   \r\n1e-3,\t2,3  \r\n\n";
    let t = parse(text).unwrap();
    assert_eq!(t.time, vec![0.0, 1e-3]);
    assert_eq!(t.x, vec![1.5, 2.0]);
    assert_eq!(t.y, vec![2.0, 3.0]);
}

#[test]
fn force_columns() {
    let text = "\"time\",\"hand.force.x\",\"hand.force.y\",\"hand.force_derivative.x\",\
                \"hand.force_derivative.y\",\"hand.force_second_derivative.x\",\
                \"hand.force_second_derivative.y\"\n0,1,2,3,4,5,6\n";
    let t = parse_csv(text.as_bytes(), &Columns::force()).unwrap();
    assert_eq!(t.x, vec![1.0]);
    assert_eq!(t.vy, Some(vec![4.0]));
    assert_eq!(t.ay, Some(vec![6.0]));
}

#[test]
fn bad_number_names_line_and_column() {
    let e = err("time,hand.x,hand.y\n0,1,2\n0.1,1,2\n0.2,1,abc\n");
    assert_eq!(e, "line 4, column \"hand.y\": \"abc\" is not a number");
    // Blank lines count: the editor's line number is reported.
    let e = err("time,hand.x,hand.y\n\n0,1,2\n\n0.1,x1,2\n");
    assert!(e.starts_with("line 5, column \"hand.x\""), "{e}");
    let e = err("time,hand.x,hand.y\r\n\r\n   \r\n0,1,2\r\n0.1,1,zz\r\n");
    assert!(e.starts_with("line 5, column \"hand.y\": \"zz\""), "{e}");
    let e = err("time,hand.x,hand.y\n0,,2\n");
    assert!(
        e.contains("line 2") && e.contains("\"hand.x\"") && e.contains("empty"),
        "{e}"
    );
}

#[test]
fn non_finite_values_are_rejected_with_line_and_column() {
    for bad in ["nan", "NaN", "inf", "-inf", "infinity", "1e999"] {
        let e = err(&format!("time,hand.x,hand.y\n0,1,2\n0.1,1,{bad}\n"));
        assert!(
            e.contains("line 3") && e.contains("\"hand.y\"") && e.contains("non-finite"),
            "{bad}: {e}"
        );
    }
    let e = err("\"time\",\"hand.x\",\"hand.y\",\"hand.velocity.x\",\"hand.velocity.y\"\n0,1,2,3,4\n0.1,1,2,NaN,4\n");
    assert!(
        e.contains("line 3") && e.contains("\"hand.velocity.x\""),
        "{e}"
    );
}

#[test]
fn missing_column_is_named_with_the_available_ones() {
    let e = err("\"time\",\"hand.x\",\"elbow.angle\"\n0,1,2\n");
    assert_eq!(
        e,
        "missing column \"hand.y\"; available columns: \"time\", \"hand.x\", \"elbow.angle\""
    );
    let e = err("t,hand.x,hand.y\n0,1,2\n");
    assert!(e.starts_with("missing column \"time\""), "{e}");
}

#[test]
fn unequal_row_lengths_are_rejected() {
    let e = err("time,hand.x,hand.y\n0,1,2\n0.1,1\n");
    assert_eq!(e, "line 3: 2 fields, but the header has 3 columns");
    let e = err("time,hand.x,hand.y\n0,1,2,3\n");
    assert!(e.contains("line 2: 4 fields"), "{e}");
}

#[test]
fn time_must_increase() {
    let e = err("time,hand.x,hand.y\n0,1,2\n0.1,1,2\n0.1,1,2\n");
    assert!(e.starts_with("line 4: time 0.1 s does not increase"), "{e}");
}

#[test]
fn empty_and_header_only_files() {
    assert!(matches!(parse(""), Err(Error::NoHeader)));
    assert!(matches!(parse("\n \n"), Err(Error::NoHeader)));
    let t = parse("time,hand.x,hand.y\n").unwrap();
    assert!(t.is_empty());
    let e = fit(&t, &Options::default()).unwrap_err();
    assert!(matches!(e, Error::TooFewPoints { .. }), "{e}");
}

#[test]
fn duplicate_needed_column_is_an_error() {
    let e = err("time,hand.x,hand.x,hand.y\n0,1,2,3\n");
    assert!(e.contains("\"hand.x\" appears more than once"), "{e}");
}

#[test]
fn bad_quoting_and_missing_file() {
    let e = parse_csv(&b"time,hand.x,hand.y\n0,1,\xff\n"[..], &Columns::hand()).unwrap_err();
    assert!(matches!(e, Error::Csv { line: Some(2), .. }), "{e}");
    let p = common::tmp_path("does-not-exist.csv");
    let e = read_csv(&p, &Columns::hand()).unwrap_err().to_string();
    assert!(
        e.starts_with("cannot read ") && e.contains("does-not-exist.csv"),
        "{e}"
    );
}
