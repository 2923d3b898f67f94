//! Damaged exports never take the process down: a proptest mutates exported controller
//! folders (any number of `controller.json` set to 0, small, huge or overflowing values;
//! CSV entries made NaN, infinite, out of range or not numbers; lines dropped or doubled;
//! files removed) and loads each one with `from_export` in a child process under a 4 GiB
//! address-space limit (`prlimit`), so that an abort on an allocation or a panic is seen as
//! a failed case rather than passing unseen. Every case must end in `Ok` or a typed error.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use dss_nn::controller::ControllerKind;
use dss_nn::export::{from_export, write_export};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use proptest::prelude::*;
use serde_json::Value;

/// The DSS controllers of `configs/paper.toml` (the QM rig: `lqr-nn-inverse` reads a
/// component plant's target state).
const PAPER_KINDS: [ControllerKind; 4] = [
    ControllerKind::Lqr,
    ControllerKind::LqrNnEmod,
    ControllerKind::LqrNnParamError,
    ControllerKind::LqrNnComposite,
];

const DIR_VAR: &str = "DSS_NN_EXPORT_FUZZ_DIR";
const ID_VAR: &str = "DSS_NN_EXPORT_FUZZ_ID";

/// The exports every case starts from: `paper.toml` and `paper-discrete.toml` (law (32)
/// with its state source, the composite law with velocity model), every kind.
fn pristine() -> &'static [PathBuf; 2] {
    static DIRS: OnceLock<[PathBuf; 2]> = OnceLock::new();
    DIRS.get_or_init(|| {
        let root = std::env::temp_dir().join(format!("dss-nn-export-fuzz-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        ["paper.toml", "paper-discrete.toml"].map(|name| {
            let sc = Scenario::load(
                &Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("configs")
                    .join(name),
            )
            .unwrap();
            let setup = Setup::new(&sc).unwrap();
            let dir = root.join(name);
            write_export(&setup, &PAPER_KINDS, &dir).unwrap();
            dir
        })
    })
}

/// Every number of a JSON value, as a path of object keys and array indices.
fn number_paths(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Number(_) => out.push(path.clone()),
        Value::Object(m) => {
            for (k, x) in m {
                path.push(Value::String(k.clone()));
                number_paths(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Value::from(i));
                number_paths(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k {
        Value::String(k) => &mut v[k.as_str()],
        Value::Number(i) => &mut v[i.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

/// Values a damaged size or parameter may take.
const JSON_VALUES: [&str; 12] = [
    "0",
    "1",
    "2",
    "3",
    "17",
    "4097",
    "65536",
    "1000000000",
    "4294967296",
    "9007199254740993",
    "18446744073709551615",
    "1e308",
];

/// Replacements of one CSV entry.
const CSV_VALUES: [&str; 8] = ["NaN", "inf", "-inf", "1e999", "", "x", "1e308", "0x10"];

#[derive(Debug, Clone)]
enum Mutation {
    /// Set the `k`-th number of `controller.json` to `JSON_VALUES[v]`.
    Json { k: usize, v: usize },
    /// Set entry `k` of the `f`-th CSV to `CSV_VALUES[v]`.
    Entry { f: usize, k: usize, v: usize },
    /// Drop (`dup = false`) or double line `k` of the `f`-th CSV.
    Line { f: usize, k: usize, dup: bool },
    /// Remove the `f`-th file of the folder (the JSON among them).
    Remove { f: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<usize>(), 0..JSON_VALUES.len()).prop_map(|(k, v)| Mutation::Json { k, v }),
        2 => (any::<usize>(), any::<usize>(), 0..CSV_VALUES.len())
            .prop_map(|(f, k, v)| Mutation::Entry { f, k, v }),
        1 => (any::<usize>(), any::<usize>(), any::<bool>())
            .prop_map(|(f, k, dup)| Mutation::Line { f, k, dup }),
        1 => any::<usize>().prop_map(|f| Mutation::Remove { f }),
    ]
}

fn files(folder: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| ext.is_empty() || p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

fn apply(folder: &Path, m: &Mutation) {
    match *m {
        Mutation::Json { k, v } => {
            let path = folder.join("controller.json");
            if !path.exists() {
                return; // removed by an earlier mutation
            }
            let mut json: Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            let mut paths = Vec::new();
            number_paths(&json, &mut Vec::new(), &mut paths);
            let p = &paths[k % paths.len()];
            *at(&mut json, p) = serde_json::from_str(JSON_VALUES[v]).unwrap();
            std::fs::write(&path, serde_json::to_string_pretty(&json).unwrap()).unwrap();
        }
        Mutation::Entry { f, k, v } => {
            let csvs = files(folder, "csv");
            let Some(path) = csvs.get(f % csvs.len().max(1)) else {
                return;
            };
            let text = std::fs::read_to_string(path).unwrap();
            let mut entries: Vec<Vec<String>> = text
                .lines()
                .map(|l| l.split(',').map(str::to_string).collect())
                .collect();
            let n: usize = entries.iter().map(Vec::len).sum();
            if n > 0 {
                let mut k = k % n;
                for row in &mut entries {
                    if k < row.len() {
                        row[k] = CSV_VALUES[v].to_string();
                        break;
                    }
                    k -= row.len();
                }
            }
            let lines: Vec<String> = entries.iter().map(|r| r.join(",")).collect();
            std::fs::write(path, lines.join("\n")).unwrap();
        }
        Mutation::Line { f, k, dup } => {
            let csvs = files(folder, "csv");
            let Some(path) = csvs.get(f % csvs.len().max(1)) else {
                return;
            };
            let text = std::fs::read_to_string(path).unwrap();
            let mut lines: Vec<&str> = text.lines().collect();
            if !lines.is_empty() {
                let k = k % lines.len();
                if dup {
                    lines.insert(k, lines[k]);
                } else {
                    lines.remove(k);
                }
            }
            std::fs::write(path, lines.join("\n")).unwrap();
        }
        Mutation::Remove { f } => {
            let all = files(folder, "");
            if let Some(p) = all.get(f % all.len().max(1)) {
                std::fs::remove_file(p).unwrap();
            }
        }
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// Loads the export of `dir` for `id` in a child process under a 4 GiB address-space limit;
/// returns the child's printed outcome. A child killed by a signal (abort) or failing its
/// test (panic) fails the case.
fn load_in_child(dir: &Path, id: &str) -> Result<String, String> {
    let exe = std::env::current_exe().unwrap();
    let o = Command::new("prlimit")
        .arg("--as=4294967296")
        .arg("--")
        .arg(exe)
        .args(["export_fuzz_cli::child_loads_one_export", "--exact"])
        .args(["--ignored", "--nocapture", "--test-threads=1", "--quiet"])
        .env(DIR_VAR, dir)
        .env(ID_VAR, id)
        .output()
        .map_err(|e| format!("prlimit: {e}"))?;
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    if o.status.success() && stdout.contains("outcome:") {
        Ok(stdout)
    } else {
        Err(format!(
            "{}: {} \nstdout: {stdout}\nstderr: {}",
            dir.display(),
            o.status,
            String::from_utf8_lossy(&o.stderr)
        ))
    }
}

/// The child of [`load_in_child`]: ignored in ordinary runs (it has nothing to load).
#[test]
#[ignore = "the child process of damaged_exports_are_refused_never_aborted"]
fn child_loads_one_export() {
    let dir = std::env::var_os(DIR_VAR).expect("run by load_in_child");
    let id = std::env::var(ID_VAR).unwrap();
    match from_export(Path::new(&dir), &id) {
        Ok(_) => println!("outcome: ok"),
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.is_empty());
            println!("outcome: error: {msg}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn damaged_exports_are_refused_never_aborted(
        base in 0..2usize,
        kind in 0..PAPER_KINDS.len(),
        mutations in proptest::collection::vec(mutation(), 1..4),
        case in any::<u64>(),
    ) {
        let id = PAPER_KINDS[kind].id();
        let from = pristine()[base].join(id);
        let dir = pristine()[base].parent().unwrap().join(format!("case-{case:016x}"));
        copy_dir(&from, &dir.join(id));
        for m in &mutations {
            apply(&dir.join(id), m);
        }
        let outcome = load_in_child(&dir, id);
        let _ = std::fs::remove_dir_all(&dir);
        prop_assert!(outcome.is_ok(), "{:?}: {}", mutations, outcome.unwrap_err());
    }
}

/// Declared sizes of 1e9 rows and columns and law parameters with no file to
/// check against are refused in this process, with the field named.
#[test]
fn huge_declared_sizes_are_refused_before_allocating() {
    let id = "lqr-nn-composite";
    let from = pristine()[0].join(id);
    type Edit = (&'static [&'static str], &'static str);
    let cases: [(Vec<Edit>, &str); 6] = [
        // every size of A consistent with n_states, 1e9 each
        (
            vec![
                (&["n_states"], "1000000000"),
                (&["linear", "A", "rows"], "1000000000"),
                (&["linear", "A", "cols"], "1000000000"),
            ],
            "exceeds the cap of 4096",
        ),
        (
            vec![(&["compensator", "W0", "rows"], "4096")],
            "cannot hold",
        ),
        (
            vec![(&["compensator", "law", "taps"], "100000")],
            "compensator.law.taps",
        ),
        (
            vec![(
                &["compensator", "law", "tap_spacing"],
                "18446744073709551615",
            )],
            "compensator.law.tap_spacing",
        ),
        (
            vec![(&["compensator", "law", "rate_lag"], "1048576")],
            "delay line",
        ),
        (
            vec![(
                &["compensator", "law", "velocity_tap_spacing"],
                "4294967296",
            )],
            "compensator.law.velocity_tap_spacing",
        ),
    ];
    for (i, (edits, message)) in cases.into_iter().enumerate() {
        let dir = pristine()[0].parent().unwrap().join(format!("huge-{i}"));
        copy_dir(&from, &dir.join(id));
        let file = dir.join(id).join("controller.json");
        let mut json: Value =
            serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        for (path, value) in &edits {
            let keys: Vec<Value> = path.iter().map(|k| Value::String((*k).into())).collect();
            *at(&mut json, &keys) = serde_json::from_str(value).unwrap();
        }
        std::fs::write(&file, serde_json::to_string(&json).unwrap()).unwrap();
        let e = from_export(&dir, id).unwrap_err().to_string();
        assert!(e.contains("controller.json") || e.contains(".csv"), "{e}");
        assert!(e.contains(message), "{edits:?}: {e}");
        // and in a child under the address-space limit, as the fuzz cases run
        load_in_child(&dir, id).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
