//! The README's "Your first scenario" walk-through, command by command (with a 1 s chirp to
//! keep the test short), and the one rule for relative paths seen from the CLI: a scenario's
//! road file is found next to it from any working directory.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dss-nn"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-first-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `text` with the line that starts with `key =` replaced by `line` (exactly one such line).
fn edit(text: &str, key: &str, line: &str) -> String {
    let prefix = format!("{key} =");
    assert_eq!(
        text.lines().filter(|l| l.starts_with(&prefix)).count(),
        1,
        "{key}"
    );
    text.lines()
        .map(|l| if l.starts_with(&prefix) { line } else { l })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

#[test]
fn the_readme_walk_through_gives_the_files_it_names() {
    let d = tmp("walk");
    // dss-nn --help
    let help = bin().arg("--help").output().unwrap();
    assert!(help.status.success());
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(
        help.contains("run") && help.contains("design") && help.contains("sweep"),
        "{help}"
    );
    // cp configs/paper.toml my.toml, then the three edits (the chirp of 1 s, not the README's 5)
    let paper = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/paper.toml"))
        .unwrap();
    let mut my = edit(&paper, "name", "name = \"my\"");
    my = edit(
        &my,
        "controllers",
        "controllers = [\"lqr\", \"lqr-nn-emod\"]",
    );
    my = edit(&my, "duration", "duration = 1.0");
    my = edit(&my, "ramp_time", "ramp_time = 1.0");
    std::fs::write(d.join("my.toml"), my).unwrap();
    // dss-nn run my.toml, in the directory that holds it
    let o = bin()
        .args(["run", "my.toml", "--quiet"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = d.join("out/my");
    for f in [
        "report.md",
        "summary.csv",
        "timeseries-lqr.csv",
        "timeseries-lqr-nn-emod.csv",
        "scenario.resolved.toml",
        "dss-error-y1.png",
    ] {
        assert!(out.join(f).is_file(), "out/my/{f} missing");
    }
    assert!(!out.join("timeseries-lqr-nn-param-error.csv").exists());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("lqr-nn-emod") && report.contains("dss-error-y1"),
        "{report}"
    );
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(
        summary.lines().count(),
        3,
        "header and 2 controllers: {summary}"
    );
    // 1 s at 1 ms: t = 0..1 s, 1001 samples
    let ts = std::fs::read_to_string(out.join("timeseries-lqr.csv")).unwrap();
    assert_eq!(ts.lines().count(), 1 + 1001);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_scenarios_road_file_is_found_next_to_it_from_another_cwd() {
    let d = tmp("cwd");
    std::fs::create_dir_all(d.join("tests")).unwrap();
    std::fs::create_dir_all(d.join("elsewhere")).unwrap();
    std::fs::write(d.join("tests/road.csv"), "t,d\n0,0\n0.5,0.001\n1,0\n").unwrap();
    std::fs::write(
        d.join("tests/bump.toml"),
        "controllers = [\"lqr\"]\n[signal]\nkind = \"road-csv\"\npath = \"road.csv\"\n",
    )
    .unwrap();
    let o = bin()
        .args(["run", "../tests/bump.toml", "--quiet", "--no-plots"])
        .current_dir(d.join("elsewhere"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // outputs go under the working directory; the road path resolved next to the scenario
    let resolved =
        std::fs::read_to_string(d.join("elsewhere/out/bump/scenario.resolved.toml")).unwrap();
    let road = std::fs::canonicalize(d.join("tests/road.csv")).unwrap();
    assert!(
        resolved.contains(&format!("path = {:?}", road.display().to_string())),
        "{resolved}"
    );
    assert!(!Path::new(&d.join("elsewhere/road.csv")).exists());
    let _ = std::fs::remove_dir_all(&d);
}
