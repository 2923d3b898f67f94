//! `dss-nn sweep` and `dss-nn merge` from outside: the sweep's rows equal `dss-nn run` on
//! the sampled scenarios, merged shards equal the unsharded run byte for byte, the thread
//! count does not change a byte, and bad shard specs or mismatched shard sets fail clearly.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dss_nn::scenario::Scenario;
use dss_nn::sweep::SweepTable;

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// configs/paper-sweep.toml with a 2 s chirp, written to `dir` (including the checkout's
/// paper.toml); `edit` changes the text.
fn scenario_file(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string("configs/paper-sweep.toml").unwrap();
    let paper = std::fs::canonicalize("configs/paper.toml").unwrap();
    let include = "include = \"paper.toml\"";
    assert!(text.contains(include));
    let text = text.replace(
        include,
        &format!("include = {:?}", paper.display().to_string()),
    ) + "\n[signal]\nduration = 2.0\nramp_time = 2.0\n";
    let p = dir.join("scenario.toml");
    std::fs::write(&p, edit(text)).unwrap();
    p
}

fn dss(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn ok(args: &[&str]) {
    let o = dss(args);
    assert!(
        o.status.success(),
        "dss-nn {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn fails(args: &[&str]) -> String {
    let o = dss(args);
    assert!(!o.status.success(), "dss-nn {args:?} should fail");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The files of a sweep folder, without those that record how it was made (`run.json`
/// holds the command line, `manifest.txt` the file list, `scenario.resolved.toml` the
/// scenario; a merge has no scenario file).
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| {
            !["run.json", "manifest.txt", "scenario.resolved.toml"]
                .contains(&e.file_name().to_string_lossy().as_ref())
        })
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn sweep_rows_equal_dss_nn_run_on_the_sampled_scenarios() {
    let d = tmp("equiv");
    let sc_path = scenario_file(&d, |t| t);
    let out = d.join("sweep");
    ok(&[
        "sweep",
        s(&sc_path),
        "--out",
        s(&out),
        "--samples",
        "2",
        "--quiet",
    ]);
    let table = SweepTable::from_csv(
        &std::fs::read_to_string(out.join("sweep.csv")).unwrap(),
        &Scenario::load(&sc_path)
            .unwrap()
            .controllers
            .iter()
            .map(|c| c.id().to_string())
            .collect::<Vec<_>>(),
        &out,
    )
    .unwrap();
    let base = Scenario::load(&sc_path).unwrap();
    let mut cfg = base.sweep.clone().unwrap();
    cfg.samples = 2;
    for k in 0..2 {
        // The sampled scenario as an ordinary scenario file, run by `dss-nn run`.
        let sk = cfg.sample(&base, k).1.unwrap();
        let file = d.join(format!("sample-{k}.toml"));
        std::fs::write(&file, toml::to_string(&sk).unwrap()).unwrap();
        let run_out = d.join(format!("run-{k}"));
        ok(&["run", s(&file), "--out", s(&run_out), "--quiet"]);
        let summary = std::fs::read_to_string(run_out.join("summary.csv")).unwrap();
        let mut lines = summary.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        for (ci, line) in lines.enumerate() {
            let fields: Vec<&str> = line.split(',').collect();
            let row = &table.rows[base.controllers.len() * k + ci];
            assert_eq!(fields[0], row.controller);
            // summary.csv: controller,status,diverged_at_s,<metrics>; every metric equal to
            // the bit.
            assert_eq!(fields[1], "\"ok\"");
            assert_eq!(fields[2], "");
            assert_eq!(fields.len() - 3, row.metrics.len());
            for (j, m) in row.metrics.iter().enumerate() {
                let from_run = fields[3 + j].parse::<f64>().ok();
                assert_eq!(
                    from_run,
                    *m,
                    "sample {k} {} {}",
                    row.controller,
                    header[2 + j]
                );
            }
        }
    }
}

#[test]
fn merged_shards_equal_the_unsharded_run_byte_for_byte_for_any_thread_count() {
    let d = tmp("merge");
    let sc = scenario_file(&d, |t| t);
    let nc = Scenario::load(&sc).unwrap().controllers.len();
    let n = "7";
    let (full1, full2) = (d.join("full-t1"), d.join("full-t2"));
    ok(&[
        "sweep",
        s(&sc),
        "--out",
        s(&full1),
        "--samples",
        n,
        "--threads",
        "1",
        "--quiet",
    ]);
    ok(&[
        "sweep",
        s(&sc),
        "--out",
        s(&full2),
        "--samples",
        n,
        "--threads",
        "2",
        "--quiet",
    ]);
    let reference = files(&full1);
    assert_eq!(
        reference.keys().cloned().collect::<Vec<_>>(),
        [
            "sweep-ise-cdf.png",
            "sweep-ise-cdf.svg",
            "sweep-manifest.json",
            "sweep-summary.csv",
            "sweep.csv"
        ]
    );
    assert_eq!(files(&full2), reference, "thread count changed the output");
    for f in ["run.json", "manifest.txt", "scenario.resolved.toml"] {
        assert!(full1.join(f).is_file(), "{f} missing");
    }

    let shards: Vec<PathBuf> = (1..=3).map(|i| d.join(format!("shard-{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        let spec = format!("{}/3", i + 1);
        let threads = if i == 1 { "2" } else { "1" };
        ok(&[
            "sweep",
            s(&sc),
            "--out",
            s(dir),
            "--samples",
            n,
            "--shard",
            &spec,
            "--threads",
            threads,
            "--quiet",
        ]);
    }
    // 7 samples over 3 shards: {0, 3, 6}, {1, 4}, {2, 5}.
    let rows = |dir: &Path| {
        std::fs::read_to_string(dir.join("sweep.csv"))
            .unwrap()
            .lines()
            .count()
            - 1
    };
    assert_eq!(
        shards.iter().map(|p| rows(p)).collect::<Vec<_>>(),
        [3 * nc, 2 * nc, 2 * nc]
    );
    let merged = d.join("merged");
    ok(&[
        "merge",
        s(&shards[2]),
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&merged),
        "--quiet",
    ]);
    let got = files(&merged);
    for (name, bytes) in &reference {
        assert!(got[name] == *bytes, "{name} differs after merge");
    }
    assert_eq!(got.len(), reference.len());

    // Refusals: incomplete, duplicate, foreign shard, not a sweep directory.
    let e = fails(&[
        "merge",
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&d.join("x")),
    ]);
    assert!(e.contains("incomplete set of shards: missing 3/3"), "{e}");
    let e = fails(&[
        "merge",
        s(&shards[0]),
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&d.join("x")),
    ]);
    assert!(e.contains("shard 1/3 given twice"), "{e}");
    let e = fails(&["merge", s(&full1), s(&shards[0]), "--out", s(&d.join("x"))]);
    assert!(e.contains("shard count"), "{e}");
    let e = fails(&["merge", s(&d), "--out", s(&d.join("x"))]);
    assert!(e.contains("cannot read sweep-manifest.json"), "{e}");

    // A shard of another scenario (a different seed) or another sample count.
    let other_dir = d.join("other");
    std::fs::create_dir_all(&other_dir).unwrap();
    let other = scenario_file(&other_dir, |t| t.replace("seed = 2024", "seed = 2025"));
    let foreign = d.join("foreign-3");
    ok(&[
        "sweep",
        s(&other),
        "--out",
        s(&foreign),
        "--samples",
        n,
        "--shard",
        "3/3",
        "--quiet",
    ]);
    let e = fails(&[
        "merge",
        s(&shards[0]),
        s(&shards[1]),
        s(&foreign),
        "--out",
        s(&d.join("x")),
    ]);
    assert!(
        e.contains("not shards of the same sweep: scenario hash"),
        "{e}"
    );
    let fewer = d.join("fewer-3");
    ok(&[
        "sweep",
        s(&sc),
        "--out",
        s(&fewer),
        "--samples",
        "6",
        "--shard",
        "3/3",
        "--quiet",
    ]);
    let e = fails(&[
        "merge",
        s(&shards[0]),
        s(&shards[1]),
        s(&fewer),
        "--out",
        s(&d.join("x")),
    ]);
    assert!(e.contains("not shards of the same sweep"), "{e}");

    // A truncated sweep.csv (a row lost) is refused.
    let csv = shards[1].join("sweep.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let cut: String = text.lines().take(5).map(|l| format!("{l}\n")).collect();
    std::fs::write(&csv, cut).unwrap();
    let e = fails(&[
        "merge",
        s(&shards[0]),
        s(&shards[1]),
        s(&shards[2]),
        "--out",
        s(&d.join("x")),
    ]);
    let want = format!(
        "holds 4 rows, shard 2/3 of 7 samples x {nc} controllers needs {}",
        2 * nc
    );
    assert!(e.contains(&want), "{e}");
}

#[test]
fn bad_shard_specs_and_missing_sweep_section_fail_clearly() {
    let d = tmp("bad");
    let sc = scenario_file(&d, |t| t);
    for (spec, msg) in [
        ("0/3", "shards are numbered from 1"),
        ("4/3", "index 4 exceeds the shard count 3"),
        ("x/y", "expected `i/n`"),
    ] {
        let e = fails(&["sweep", s(&sc), "--out", s(&d.join("o")), "--shard", spec]);
        assert!(e.contains("--shard") && e.contains(msg), "{spec}: {e}");
    }
    let e = fails(&["sweep", s(&sc), "--out", s(&d.join("o")), "--threads", "0"]);
    assert!(e.contains("--threads must be >= 1"), "{e}");
    let e = fails(&["sweep", "configs/paper.toml", "--out", s(&d.join("o"))]);
    assert!(e.contains("no [sweep] section"), "{e}");
    let bad = scenario_file(&d, |t| {
        t.replace("truth.strut.coulomb_friction[1]", "truth.strut.friction[1]")
    });
    let e = fails(&["sweep", s(&bad), "--out", s(&d.join("o"))]);
    assert!(
        e.contains("sweep.params[7].path")
            && e.contains("unknown parameter path `truth.strut.friction[1]`"),
        "{e}"
    );
}
