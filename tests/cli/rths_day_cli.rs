//! A structural engineer's first day: their own 2-DOF shear frame and their own record on
//! the component plant, and the mistakes such a day makes. Each test runs the command a
//! person types and checks what they are told and what is written:
//! - a record in cm/s² (PGA 30 g): warned before the run (the PGA and the stroke the
//!   reference structure needs), every row ends on the actuator's limit, labelled `limit:`,
//!   exit code 3; `--strict` refuses before anything is written;
//! - a record whose times are in ms, a structure with modes above Nyquist: warned;
//! - `k_e > K11`: refused up front, once, naming the `--set` or the file's line;
//! - errors in an included file or a `--set` name the user's file and line, not a
//!   rewritten document; one text per cause; a hint for `--set signal.kind`;
//! - the `input_scale` warning of a ground-motion record in m/s²;
//! - a run with another `--set` without `--out` goes to a new folder, and `compare` labels;
//! - a sweep whose every row fails exits 3, and its terminal summary shows J1-J9.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-rths-day-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn configs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("configs")
}

/// `dss-nn args` run in `cwd`.
fn dss_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(cwd)
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A 4 s record: a 2 Hz burst of peak `pga` (m/s²) under a Hann window, at 100 Hz; times
/// multiplied by `time_scale` (1000: a time column in ms).
fn write_record(dir: &Path, pga: f64, time_scale: f64) -> PathBuf {
    let mut text = String::from("t,ag\n");
    for i in 0..=400 {
        let t = i as f64 * 0.01;
        let w = (std::f64::consts::PI * t / 4.0).sin().powi(2);
        let a = pga * w * (2.0 * std::f64::consts::TAU * t).sin();
        text.push_str(&format!("{},{a}\n", t * time_scale));
    }
    let p = dir.join("record.csv");
    std::fs::write(&p, text).unwrap();
    p
}

/// `frame2.toml` in `dir`: the component template with a 2-DOF shear frame (1000 kg floors,
/// storey stiffness `k` N/m), the record `record.csv` (scale 1) and the rows `controllers`.
fn write_frame(dir: &Path, k: f64, controllers: &str, extra: &str) -> PathBuf {
    let template = configs().join("components-template.toml");
    let text = format!(
        "include = {template:?}\nname = \"frame2\"\ncontrollers = [{controllers}]\n{extra}\n\
         [components.numerical]\nkind = \"structure\"\ninterface_dofs = [1]\n\
         m = [[1000.0, 0.0], [0.0, 1000.0]]\ninfluence = [[1.0], [1.0]]\n\
         c = [[2000.0, -1000.0], [-1000.0, 1000.0]]\n\
         k = [[{}, {}], [{}, {k}]]\n\
         [signal]\nkind = \"ground-motion\"\npath = \"record.csv\"\nscale = 1.0\n",
        2.0 * k,
        -k,
        -k
    );
    let p = dir.join("frame2.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The `status` fields of a `summary.csv` (quoted, may hold commas).
fn statuses(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let (_, rest) = l.split_once(",\"").unwrap();
            rest.split_once("\",").unwrap().0.to_string()
        })
        .collect()
}

#[test]
fn a_record_in_gal_is_flagged_before_the_run_and_every_row_ends_on_the_stroke() {
    let d = tmp("gal");
    // 3 m/s² given in cm/s²: 300, i.e. 30.6 g
    write_record(&d, 300.0, 1.0);
    write_frame(&d, 2.0e6, "\"lqr\", \"pi-lead\"", "");
    let o = dss_in(&d, &["run", "frame2.toml", "--no-plots", "--out", "a"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    // the warnings come before the run: before the rows' own lines
    // the record as sampled at 4096 Hz peaks a little below its 300
    let pga = err.find("`signal.scale`: the peak ground acceleration is 296.751 m/s² = 30.2602 g, beyond the 2 g").unwrap();
    let stroke = err
        .find("`truth.stroke_limit`: the reference structure's interface displacement 1 reaches")
        .unwrap();
    let first_row = err.find("warning: lqr: limit: ").unwrap();
    assert!(pga < stroke && stroke < first_row, "{err}");
    for s in statuses(&d.join("a")) {
        assert!(s.starts_with("limit: "), "{s}");
        assert!(!s.contains("diverged"), "{s}");
        // `limit: stroke 7.002 mm > 7 mm at t = 0.1234 s` (or the velocity or force limit)
        let (what, at) = s["limit: ".len()..].split_once(" at t = ").unwrap();
        let (value, limit) = what.split_once(" > ").unwrap();
        let number = |s: &str| {
            s.split_whitespace()
                .rev()
                .nth(1)
                .unwrap()
                .parse::<f64>()
                .unwrap()
        };
        assert!(number(value) > number(limit), "{s}");
        assert!(
            at.trim_end_matches(" s").parse::<f64>().unwrap() < 4.0,
            "{s}"
        );
    }
    assert!(err.contains("2 of 2 rows stopped early or failed"), "{err}");
    // --strict: refused before the run, nothing written
    let o = dss_in(&d, &["run", "frame2.toml", "--strict", "--out", "b"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning(s) refused with --strict"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("b").exists());
    // the same record in m/s²: no warning, every row completes
    write_record(&d, 3.0, 1.0);
    let o = dss_in(&d, &["run", "frame2.toml", "--no-plots", "--out", "c"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    assert!(statuses(&d.join("c")).iter().all(|s| s == "ok"));
}

#[test]
fn a_record_in_ms_and_modes_above_nyquist_are_flagged() {
    let d = tmp("ms");
    write_record(&d, 3.0, 1000.0);
    write_frame(&d, 2.0e6, "\"lqr\"", "");
    let o = dss_in(&d, &["run", "frame2.toml", "--strict", "--out", "a"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("`signal.path`: the record lasts 4000 s, longer than the 600 s of any earthquake record: the time column `t` must be in s"),
        "{err}"
    );
    assert!(!d.join("a").exists());
    // a storey stiffness of 2e10 N/m: ω_max = max |λ(A_N)| = 7314.24 rad/s (1164.1 Hz; numpy's
    // eigvals of [[0, I], [-M_N⁻¹ K_N, -M_N⁻¹ C_N]] with the specimen removed), above RK4's
    // limit and Nyquist at 1/1000 s, below both at 1/4096 s (ω ts = 1.79)
    write_record(&d, 3.0, 1.0);
    write_frame(&d, 2.0e10, "\"lqr\"", "sample_time = 0.001\n");
    let o = dss_in(&d, &["run", "frame2.toml", "--strict", "--out", "b"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("`components.integration`: the numerical substructure's highest mode, 7314.24 rad/s (1164.1 Hz), gives ω ts = 7.31424, beyond RK4's stability limit 2.83"), "{err}");
    assert!(err.contains("`components.numerical`: the numerical substructure's highest mode, 1164.1 Hz, is not below the Nyquist frequency 500 Hz"), "{err}");
    // the benchmark's 4096 Hz: Nyquist 2048 Hz, ω ts = 1.77: no warning of the modes
    write_frame(&d, 2.0e10, "\"lqr\"", "");
    let o = dss_in(
        &d,
        &["run", "frame2.toml", "--strict", "--no-plots", "--out", "c"],
    );
    assert!(!stderr(&o).contains("highest mode"), "{}", stderr(&o));
}

#[test]
fn a_specimen_stiffer_than_its_storey_is_refused_once_where_it_was_given() {
    let d = tmp("ke");
    write_record(&d, 3.0, 1.0);
    write_frame(&d, 2.0e6, "\"lqr\"", "");
    // K11 = 4e6 N/m
    let o = dss_in(
        &d,
        &[
            "run",
            "frame2.toml",
            "--set",
            "components.specimen.k_e=5e6",
            "--out",
            "a",
        ],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(
        err.trim_end(),
        "Error: --set components.specimen.k_e=5e6: `components.specimen.k_e`: the specimen stiffness 5000000 N/m is larger than the structure's k[0][0] = 4000000 N/m: the numerical substructure would have a negative stiffness (k_e <= K11 is required)"
    );
    // in the user's own file: its line
    let text = std::fs::read_to_string(d.join("frame2.toml")).unwrap();
    std::fs::write(
        d.join("frame2.toml"),
        format!("{text}[components.specimen]\nk_e = 5e6\n"),
    )
    .unwrap();
    let o = dss_in(&d, &["run", "frame2.toml", "--out", "b"]);
    let err = stderr(&o);
    let line = text.lines().count() + 2;
    assert!(
        err.starts_with(&format!(
            "Error: frame2.toml, line {line}: `components.specimen.k_e`: the specimen stiffness"
        )),
        "{err}"
    );
    assert_eq!(err.matches("k_e <= K11").count(), 1, "{err}");
    assert!(!d.join("a").exists() && !d.join("b").exists());
}

#[test]
fn messages_name_the_users_own_file_line_or_set() {
    let d = tmp("lines");
    let case1 = configs().join("vrths-case1.toml");
    let record = configs().join("../data/vrths/el-centro-1940-ns.csv");
    let head = format!("include = {case1:?}\nname = \"mine\"\n[signal]\npath = {record:?}\n");
    // a 6-line file including case 1: the error at its own line 6
    std::fs::write(
        d.join("mine.toml"),
        format!("{head}[design]\nlqr_r = -1.0\n"),
    )
    .unwrap();
    let o = dss_in(&d, &["run", "mine.toml"]);
    assert_eq!(
        stderr(&o).trim_end(),
        "Error: mine.toml, line 6: `design.lqr_r`: must be > 0, got -1"
    );
    // an unknown key: its line, no quoted snippet of a rewritten document
    std::fs::write(
        d.join("mine.toml"),
        format!("{head}[design]\nlqr_rr = 1.0\n"),
    )
    .unwrap();
    let err = stderr(&dss_in(&d, &["run", "mine.toml"]));
    assert!(
        err.starts_with("Error: mine.toml, line 6: unknown field `lqr_rr`, expected one of"),
        "{err}"
    );
    assert!(
        err.trim_end().ends_with("(in `design.lqr_rr`)") && !err.contains(" | "),
        "{err}"
    );
    // a key of the included file: that file and its line
    std::fs::write(d.join("mine.toml"), &head).unwrap();
    let err = stderr(&dss_in(
        &d,
        &["run", "mine.toml", "--set", "design.method=\"bogus\""],
    ));
    assert!(
        err.starts_with("Error: --set design.method=\"bogus\": unknown variant `bogus`"),
        "{err}"
    );
    let err = stderr(&dss_in(
        &d,
        &["run", "mine.toml", "--set", "truth.model=rigid-body"],
    ));
    let truth_line = std::fs::read_to_string(&case1)
        .unwrap()
        .lines()
        .position(|l| l.starts_with("command_span = "))
        .unwrap()
        + 1;
    assert!(
        err.starts_with(&format!(
            "Error: {}, line {truth_line}: unknown field `command_span`",
            case1.display()
        )),
        "{err}"
    );
    assert!(err.contains("hint: `--set truth.model=rigid-body` changes the model of [truth], but the file's keys of the old model stay (`command_span` here)"), "{err}");
    let err = stderr(&dss_in(&d, &["run", "mine.toml", "--set", "sensors.sed=3"]));
    assert!(
        err.starts_with("Error: --set sensors.sed=3: unknown field `sed`"),
        "{err}"
    );
    // the kind of the signal: the user's line 4 holds the record's `path`
    let err = stderr(&dss_in(
        &d,
        &["run", "mine.toml", "--set", "signal.kind=chirp"],
    ));
    assert!(
        err.starts_with("Error: mine.toml, line 4: unknown field `path`"),
        "{err}"
    );
    assert!(err.contains("hint: `--set signal.kind=chirp` changes the kind of [signal], but the file's keys of the old kind stay (`path` here)"), "{err}");
    // one text per cause
    let err = stderr(&dss_in(&d, &["run", "missing.toml"]));
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    // the input_scale warning in the record's unit; 0.4 x 3.13493 m/s² = 1.25397 m/s² at the
    // record's own times, 1.25371 m/s² sampled at 4096 Hz between them
    let err = stderr(&dss_in(
        &d,
        &[
            "run",
            "mine.toml",
            "--controllers",
            "lqr-nn-composite",
            "--set",
            "nn.composite.input_scale=100",
            "--strict",
        ],
    ));
    assert!(
        err.contains("(input_scale = 100 s²/m, max|d| = 1.25371 m/s²)"),
        "{err}"
    );
    assert!(!err.contains(" mm"), "{err}");
}

#[test]
fn a_run_of_another_scenario_never_replaces_the_folder_and_compare_takes_labels() {
    let d = tmp("overwrite");
    write_record(&d, 3.0, 1.0);
    write_frame(&d, 2.0e6, "\"lqr\", \"pi-lead\"", "");
    let o = dss_in(&d, &["run", "frame2.toml", "--no-plots"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let base = d.join("out/frame2");
    let before = std::fs::read(base.join("summary.csv")).unwrap();
    // the command of the day: another weight, one row, no --out
    let args = [
        "run",
        "frame2.toml",
        "--set",
        "design.lqr_r=1e-3",
        "--controllers",
        "lqr",
        "--no-plots",
    ];
    let o = dss_in(&d, &args);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert_eq!(std::fs::read(base.join("summary.csv")).unwrap(), before);
    let note = err
        .lines()
        .find(|l| l.starts_with("note: out/frame2 holds a run of another scenario"))
        .unwrap();
    let other = note
        .split(" goes to ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap();
    assert!(
        other.starts_with("out/frame2-") && other.len() == "out/frame2-".len() + 8,
        "{note}"
    );
    assert_eq!(statuses(&d.join(other)).len(), 1);
    // the same command again: the same folder, no new one
    let o = dss_in(&d, &args);
    assert!(
        stderr(&o).contains(&format!("goes to {other} ")),
        "{}",
        stderr(&o)
    );
    let folders = std::fs::read_dir(d.join("out")).unwrap().count();
    assert_eq!(folders, 2);
    // --out writes where it says, as before
    let o = dss_in(
        &d,
        &[
            "run",
            "frame2.toml",
            "--set",
            "design.lqr_r=1e-3",
            "--no-plots",
            "--out",
            "out/frame2",
        ],
    );
    assert!(
        o.status.success() && !stderr(&o).contains("note:"),
        "{}",
        stderr(&o)
    );
    assert_ne!(std::fs::read(base.join("summary.csv")).unwrap(), before);
    // compare: runs of one scenario by their folders, or by the labels given
    let header = |dir: &str| {
        std::fs::read_to_string(d.join(dir).join("compare.csv"))
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    let o = dss_in(
        &d,
        &["compare", "out/frame2", other, "--no-plots", "--out", "c1"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let name = other.trim_start_matches("out/");
    assert_eq!(
        header("c1"),
        format!("controller,metric,frame2,{name},{name}/frame2")
    );
    let o = dss_in(
        &d,
        &[
            "compare",
            "out/frame2",
            other,
            "--label",
            "base,r1e-3",
            "--no-plots",
            "--out",
            "c2",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(header("c2"), "controller,metric,base,r1e-3,r1e-3/base");
    let o = dss_in(
        &d,
        &[
            "compare",
            "out/frame2=base",
            &format!("{other}=small r"),
            "--no-plots",
            "--out",
            "c3",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(header("c3"), "controller,metric,base,small r,small r/base");
    let o = dss_in(
        &d,
        &[
            "compare",
            "out/frame2",
            other,
            "--label",
            "x,x",
            "--out",
            "c4",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("the label `x` names two run folders"),
        "{}",
        stderr(&o)
    );
    let o = dss_in(
        &d,
        &[
            "compare",
            "out/frame2",
            other,
            "--label",
            "x",
            "--out",
            "c5",
        ],
    );
    assert!(
        stderr(&o).contains("--label: 1 labels for 2 run folders"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_sweep_whose_rows_all_fail_exits_3_and_its_summary_shows_the_criteria() {
    let d = tmp("sweep");
    let sweep = configs().join("vrths-case1-sweep.toml");
    let s = sweep.to_str().unwrap();
    let o = dss_in(
        &d,
        &[
            "sweep",
            s,
            "--samples",
            "2",
            "--controllers",
            "lqr",
            "--threads",
            "1",
            "--out",
            "a",
        ],
    );
    let out = stdout(&o);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.contains("J1 (ms), J2-J9 (%): median / worst over the ok samples"),
        "{out}"
    );
    let row = out.lines().rev().find(|l| l.starts_with("lqr ")).unwrap();
    // nine median/worst pairs, J2 a percentage with two decimals
    let pairs: Vec<&str> = row.split_whitespace().skip(1).collect();
    assert_eq!(pairs.len(), 9, "{row}");
    assert!(
        pairs[1]
            .split('/')
            .all(|v| v.split_once('.').unwrap().1.len() == 2),
        "{row}"
    );
    // 40 times the record: every row stops on a limit
    let o = dss_in(
        &d,
        &[
            "sweep",
            s,
            "--samples",
            "2",
            "--controllers",
            "lqr",
            "--threads",
            "1",
            "--set",
            "signal.scale=16",
            "--out",
            "b",
        ],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("b/sweep.csv")).unwrap();
    assert_eq!(csv.matches(",limit,").count(), 2, "{csv}");
    let summary = std::fs::read_to_string(d.join("b/sweep-summary.csv")).unwrap();
    assert!(
        summary.starts_with("controller,samples,ok,diverged,limit,failed,"),
        "{summary}"
    );
    assert!(
        summary
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("lqr,2,0,0,2,0,"),
        "{summary}"
    );
    assert!(
        stderr(&o).contains("2 of 2 rows stopped early or failed"),
        "{}",
        stderr(&o)
    );
}
