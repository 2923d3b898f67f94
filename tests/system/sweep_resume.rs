//! The completed samples of a sweep on disk (`sweep::resume`): a resumed sweep reads back
//! exactly the rows it saved, only complete samples count, and the partial results of
//! another sweep are refused.

use std::path::PathBuf;

use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use dss_nn::sweep::{Manifest, Partial, Shard, SweepTable, empty_table, run_samples};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-sresume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn scenario(seed: u64) -> Scenario {
    Scenario::from_toml_str(
        &format!(
            "name = \"r\"\ncontrollers = [\"lqr\", \"lqr-nn-emod\"]\n\
             [signal]\nduration = 0.5\nramp_time = 0.5\ndelays = [0.0, 0.1]\n\
             [sweep]\nsamples = 6\nseed = {seed}\n\
             [[sweep.params]]\npath = \"truth.body.mass_scale\"\nuniform = {{ lo = 0.9, hi = 1.3 }}\n\
             [[sweep.params]]\npath = \"truth.strut.stiffness_scale[0]\"\nuniform = {{ lo = -0.5, hi = 1.0 }}\n"
        ),
        "r.toml",
    )
    .unwrap()
}

#[test]
fn saved_samples_read_back_exactly_and_only_complete_ones_count() {
    let sc = scenario(3);
    let setup = Setup::new(&sc).unwrap();
    let cfg = sc.sweep.clone().unwrap();
    let layout = empty_table(&setup, &cfg);
    let manifest = Manifest::new(&sc, &cfg, Shard::ALL, &layout).unwrap();
    let out = tmp("exact");
    let all = run_samples(&setup, &cfg, &[0, 1, 2, 3, 4, 5], &|_, _| {}).unwrap();
    // some samples fail (a negative stiffness scale): their rows carry a detail text
    assert!(
        all.iter().any(|r| !r.detail.is_empty()),
        "no failed sample to round-trip"
    );
    let (p, done) = Partial::open(&out, &manifest, &layout, Shard::ALL, false).unwrap();
    assert!(done.is_empty());
    for k in [0, 2, 3, 5] {
        let rows: Vec<_> = all.iter().filter(|r| r.sample == k).cloned().collect();
        p.save(k, &rows).unwrap();
    }
    // a sample file with one controller's row missing is not complete
    let one: Vec<_> = all
        .iter()
        .filter(|r| r.sample == 4)
        .take(1)
        .cloned()
        .collect();
    p.save(4, &one).unwrap();
    drop(p);
    let (p, done) = Partial::open(&out, &manifest, &layout, Shard::ALL, true).unwrap();
    let expect: Vec<_> = all
        .iter()
        .filter(|r| [0, 2, 3, 5].contains(&r.sample))
        .cloned()
        .map(|mut r| {
            // the CSV writer keeps a detail on one line with ' for "
            r.detail = r.detail.replace(['\n', '\r'], " ").replace('"', "'");
            r
        })
        .collect();
    assert_eq!(done, expect);
    // the table of the resumed sweep is the uninterrupted one, byte for byte
    let rest = run_samples(&setup, &cfg, &[1, 4], &|_, _| {}).unwrap();
    let mut resumed = SweepTable {
        rows: done.into_iter().chain(rest).collect(),
        ..layout.clone()
    };
    resumed.sort();
    let whole = SweepTable {
        rows: all,
        ..layout.clone()
    };
    assert_eq!(resumed.to_csv().unwrap(), whole.to_csv().unwrap());
    p.finish().unwrap();
    assert!(!out.join("sweep-partial").exists());
}

#[test]
fn partial_results_of_another_sweep_are_refused_and_a_fresh_start_clears_them() {
    let out = tmp("other");
    let open = |seed: u64, resume: bool| {
        let sc = scenario(seed);
        let setup = Setup::new(&sc).unwrap();
        let cfg = sc.sweep.clone().unwrap();
        let layout = empty_table(&setup, &cfg);
        let m = Manifest::new(&sc, &cfg, Shard::ALL, &layout).unwrap();
        let rows = run_samples(&setup, &cfg, &[0], &|_, _| {}).unwrap();
        (Partial::open(&out, &m, &layout, Shard::ALL, resume), rows)
    };
    let (p, rows) = open(1, false);
    let (p, _) = p.unwrap();
    p.save(0, &rows).unwrap();
    drop(p);
    let (e, _) = open(2, true);
    let e = e.unwrap_err().to_string();
    assert!(
        e.contains("cannot resume") && e.contains("without --resume"),
        "{e}"
    );
    assert!(out.join("sweep-partial/sample-0.csv").is_file());
    // another file of the user's in the folder is left alone by a fresh start
    std::fs::write(out.join("sweep-partial/notes.txt"), "mine").unwrap();
    let (p, _) = open(2, false);
    let (p, done) = p.unwrap();
    assert!(done.is_empty());
    assert!(!out.join("sweep-partial/sample-0.csv").exists());
    p.finish().unwrap();
    assert!(out.join("sweep-partial/notes.txt").is_file());
}

#[test]
fn manifests_of_earlier_versions_are_read_and_file_hashes_compare_by_key() {
    use dss_nn::sweep::{InputFile, input_mismatch};
    // a manifest of an earlier version: no input_files
    let old = r#"{"format": 1, "scenario": "r", "scenario_hash": "fnv1a64:9a1e8352e6029fb6",
        "samples": 2, "seed": 1, "shard": "1/1", "controllers": ["lqr"],
        "columns": ["truth.body.mass_scale"], "rows": 2}"#;
    let old: Manifest = serde_json::from_str(old).unwrap();
    assert!(old.input_files.is_empty());
    assert_eq!(input_mismatch(&old, &old), None);
    // written back without the field: the bytes of an earlier version
    assert!(!serde_json::to_string(&old).unwrap().contains("input_files"));
    let file = |path: &str, hash: &str| InputFile {
        key: "signal.path".into(),
        path: path.into(),
        hash: hash.into(),
    };
    let new = Manifest {
        input_files: vec![file("road.csv", "fnv1a64:0000000000000001")],
        ..old.clone()
    };
    assert_eq!(input_mismatch(&new, &new), None);
    assert_eq!(
        input_mismatch(&old, &new).unwrap(),
        "road.csv (`signal.path`) has its hash recorded on one side only (a sweep of an \
         earlier dss-nn version records none)"
    );
    // the same bytes under another name (a shard run from another directory) are the same
    let moved = Manifest {
        input_files: vec![file("../x/road.csv", "fnv1a64:0000000000000001")],
        ..old.clone()
    };
    assert_eq!(input_mismatch(&new, &moved), None);
    let edited = Manifest {
        input_files: vec![file("road.csv", "fnv1a64:0000000000000002")],
        ..old.clone()
    };
    assert_eq!(
        input_mismatch(&new, &edited).unwrap(),
        "road.csv (`signal.path`) changed: fnv1a64:0000000000000001 vs fnv1a64:0000000000000002"
    );
}
