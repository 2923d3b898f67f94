//! `--set key.path=value` and `--controllers a,b` of `run`, `design` and `sweep`: applied
//! before the scenario is parsed (the same checks as the file), shown in the resolved
//! scenario, refused with the key named, nothing written.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dss-nn"))
}

fn msd() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/msd.toml")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-overrides-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn set_and_controllers_apply_and_show_in_the_resolved_scenario() {
    let out = tmp("ok");
    let o = bin()
        .arg("run")
        .arg(msd())
        .args(["--out", out.to_str().unwrap(), "--quiet", "--no-plots"])
        .args([
            "--set",
            "design.lqr_r=0.02",
            "--set",
            "signal.amplitude=0.005",
        ])
        .args(["--controllers", "lqr"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let resolved = std::fs::read_to_string(out.join("scenario.resolved.toml")).unwrap();
    assert!(resolved.contains("lqr_r = 0.02"), "{resolved}");
    assert!(resolved.contains("amplitude = 0.005"), "{resolved}");
    assert!(resolved.contains("controllers = [\"lqr\"]"), "{resolved}");
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().skip(1).collect();
    assert_eq!(rows.len(), 1, "{summary}");
    assert!(rows[0].starts_with("lqr,"), "{summary}");
    // the resolved scenario reproduces the overridden run
    let again = tmp("again");
    let o = bin()
        .arg("run")
        .arg(out.join("scenario.resolved.toml"))
        .args(["--out", again.to_str().unwrap(), "--quiet", "--no-plots"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(again.join("summary.csv")).unwrap(),
        summary
    );
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&again);
}

#[test]
fn bad_overrides_are_refused_with_the_key_and_nothing_is_written() {
    for (name, args, words) in [
        (
            "unknown",
            vec!["--set", "design.lqr_rr=1"],
            vec!["design.lqr_rr", "unknown field"],
        ),
        (
            "value",
            vec!["--set", "design.lqr_r=-1"],
            vec!["design.lqr_r", "must be > 0"],
        ),
        (
            "type",
            vec!["--set", "design.lqr_r=fast"],
            vec!["design.lqr_r"],
        ),
        (
            "index",
            vec!["--set", "signal.delays[3]=1"],
            vec!["signal.delays[3]", "out of range"],
        ),
        (
            "syntax",
            vec!["--set", "design.lqr_r"],
            vec!["expected key.path=value"],
        ),
        (
            "controller",
            vec!["--controllers", "lqr,bogus"],
            vec!["controllers[1]", "bogus"],
        ),
    ] {
        let out = tmp(name);
        for cmd in ["run", "design"] {
            let o = bin()
                .arg(cmd)
                .arg(msd())
                .args(["--out", out.to_str().unwrap(), "--quiet"])
                .args(&args)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(1), "{name} {cmd}: {err}");
            for w in &words {
                assert!(err.contains(w), "{name} {cmd}: `{w}` not in: {err}");
            }
            assert!(!out.exists(), "{name} {cmd}: something was written");
        }
    }
}
