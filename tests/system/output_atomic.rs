//! Atomic file writes and exact CSV round trips.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use dss_nn::io::OutputError;
use dss_nn::io::atomic::{AtomicWriter, write_atomic};
use dss_nn::io::float::format_f64;
use dss_nn::io::table::{CsvTable, write_csv_atomic};

/// A fresh, empty directory per test under cargo's integration-test scratch dir.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("output_atomic_{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn write_atomic_creates_and_replaces() {
    let dir = scratch("replace");
    let path = dir.join("out.txt");
    write_atomic(&path, b"first").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"first");
    write_atomic(&path, b"second, longer content").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"second, longer content");
    write_atomic(&path, b"").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"");
    assert_eq!(entries(&dir), vec!["out.txt"]);
}

#[test]
fn write_atomic_into_missing_directory_fails_cleanly() {
    let dir = scratch("missing");
    let path = dir.join("no_such_dir").join("out.txt");
    assert!(write_atomic(&path, b"x").is_err());
    assert_eq!(entries(&dir), Vec::<String>::new());
    assert!(write_atomic(Path::new("/"), b"x").is_err());
}

#[test]
fn dropped_uncommitted_writer_leaves_nothing() {
    let dir = scratch("drop");
    let path = dir.join("big.csv");
    {
        let mut w = AtomicWriter::create(&path).unwrap();
        assert_eq!(w.target(), path.as_path());
        let tmp = w.temp_path().to_path_buf();
        assert_eq!(tmp.parent(), Some(dir.as_path()));
        let tmp_name = tmp.file_name().unwrap().to_string_lossy().into_owned();
        assert!(tmp_name.starts_with(".big.csv.tmp-"), "{tmp_name}");
        for _ in 0..10_000 {
            w.write_all(b"0123456789\n").unwrap();
        }
        w.flush().unwrap();
        assert!(tmp.exists());
        assert!(!path.exists());
    }
    assert_eq!(entries(&dir), Vec::<String>::new());

    // an existing target survives an abandoned rewrite untouched
    write_atomic(&path, b"old").unwrap();
    {
        let mut w = AtomicWriter::create(&path).unwrap();
        w.write_all(b"new but abandoned").unwrap();
    }
    assert_eq!(fs::read(&path).unwrap(), b"old");
    assert_eq!(entries(&dir), vec!["big.csv"]);
}

#[test]
fn committed_writer_streams_and_two_writers_do_not_collide() {
    let dir = scratch("commit");
    let path = dir.join("a.txt");
    let mut w1 = AtomicWriter::create(&path).unwrap();
    let mut w2 = AtomicWriter::create(&path).unwrap();
    assert_ne!(w1.temp_path(), w2.temp_path());
    write!(w1, "one").unwrap();
    write!(w2, "two").unwrap();
    w1.commit().unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), "one");
    w2.commit().unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), "two");
    assert_eq!(entries(&dir), vec!["a.txt"]);
}

#[test]
fn csv_round_trip_is_exact() {
    let dir = scratch("csv");
    let path = dir.join("series.csv");
    let values = [
        0.0,
        -0.0,
        0.1,
        1.0 / 3.0,
        -2.0 / 7.0,
        1e-5,
        9.999999999999999e-6,
        1e16,
        9_007_199_254_740_993.0,
        123_456_789.123_456_79,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        -f64::MAX,
        f64::EPSILON,
        std::f64::consts::PI * 1e-200,
        1.7976931348623155e308,
    ];
    let rows: Vec<Vec<f64>> = values
        .iter()
        .enumerate()
        .map(|(k, &v)| vec![k as f64 * 1e-3, v, -v * 0.5])
        .collect();
    write_csv_atomic(&path, &["t_s", "y1_m", "y2_m"], &rows).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_s,y1_m,y2_m"));
    let mut n = 0;
    for (line, row) in lines.zip(&rows) {
        let parsed: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(parsed.len(), 3);
        for (p, v) in parsed.iter().zip(row) {
            assert_eq!(p.to_bits(), v.to_bits(), "{line}");
        }
        // no absurdly long plain-notation numbers
        assert!(line.len() < 80, "{line}");
        n += 1;
    }
    assert_eq!(n, rows.len());
    assert_eq!(entries(&dir), vec!["series.csv"]);
}

#[test]
fn format_f64_forms() {
    let f = |x: f64| {
        let mut s = String::new();
        format_f64(x, &mut s);
        s
    };
    assert_eq!(f(0.1), "0.1");
    assert_eq!(f(-2.5), "-2.5");
    assert_eq!(f(1e-5), "0.00001");
    assert_eq!(f(1.5e-6), "1.5e-6");
    assert_eq!(f(1e16), "1e16");
    assert_eq!(f(0.0), "0");
    assert_eq!(f(-0.0), "-0");
}

#[test]
fn non_finite_value_is_an_error_naming_column_and_row_and_leaves_no_file() {
    let dir = scratch("nonfinite");
    let path = dir.join("bad.csv");
    let rows = (0..1000).map(|k| {
        let v = if k == 617 { f64::NAN } else { k as f64 };
        [k as f64, v]
    });
    let err = write_csv_atomic(&path, &["t_s", "u_V"], rows).unwrap_err();
    match &err {
        OutputError::NonFinite {
            column, row, value, ..
        } => {
            assert_eq!(column, "u_V");
            assert_eq!(*row, 617);
            assert!(value.is_nan());
        }
        other => panic!("unexpected error {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("u_V") && msg.contains("617") && msg.contains("bad.csv"),
        "{msg}"
    );
    assert_eq!(entries(&dir), Vec::<String>::new());

    // an existing file keeps its content
    write_csv_atomic(&path, &["a"], [[1.0]]).unwrap();
    let err = write_csv_atomic(&path, &["a"], [[2.0], [f64::NEG_INFINITY]]).unwrap_err();
    assert!(matches!(err, OutputError::NonFinite { row: 1, .. }));
    assert_eq!(fs::read_to_string(&path).unwrap(), "a\n1\n");
    assert_eq!(entries(&dir), vec!["bad.csv"]);
}

#[test]
fn wrong_row_length_is_an_error() {
    let dir = scratch("rowlen");
    let path = dir.join("r.csv");
    let err = write_csv_atomic(&path, &["a", "b"], [vec![1.0, 2.0], vec![3.0]]).unwrap_err();
    assert!(matches!(
        err,
        OutputError::RowLength {
            row: 1,
            expected: 2,
            got: 1,
            ..
        }
    ));
    assert_eq!(entries(&dir), Vec::<String>::new());
}

#[test]
fn csv_table_names_file_column_and_row_of_a_non_finite_value() {
    let mut t = CsvTable::new("summary.csv", ["controller", "status", "ise_total"]);
    t.text("lqr");
    t.quoted("diverged at \"t\"");
    t.number(0.25).unwrap();
    t.end_row().unwrap();
    t.text("a,b");
    t.quoted("ok");
    let err = t.number(f64::INFINITY).unwrap_err();
    match &err {
        OutputError::NonFinite {
            path, column, row, ..
        } => {
            assert_eq!(path, Path::new("summary.csv"));
            assert_eq!(column, "ise_total");
            assert_eq!(*row, 1);
        }
        other => panic!("unexpected error {other:?}"),
    }
    t.optional(None).unwrap();
    t.end_row().unwrap();
    assert_eq!(
        t.into_text(),
        "controller,status,ise_total\nlqr,\"diverged at 't'\",0.25\n\"a,b\",\"ok\",\n"
    );
}
