//! One rule for relative paths in a scenario, library and CLI alike: relative to the scenario
//! file's directory (`Scenario::base_dir`), whatever the current directory; a scenario parsed
//! from a string is relative to the current directory unless `with_base_dir` gives another.

use std::path::{Path, PathBuf};

use dss_nn::scenario::{Scenario, resolved};
use dss_nn::sim::Setup;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-paths-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("tests")).unwrap();
    d
}

const ROAD: &str = "t,d\n0,0\n1,0.002\n2,0.001\n";
const SCENARIO: &str =
    "controllers = [\"lqr\"]\n[signal]\nkind = \"road-csv\"\npath = \"road.csv\"\nspeed = 1.7\n";

#[test]
fn a_loaded_scenarios_road_file_is_found_next_to_it_from_any_cwd() {
    let d = dir("load");
    std::fs::write(d.join("tests/road.csv"), ROAD).unwrap();
    let file = d.join("tests/my-road.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    // the test's cwd is the package root, which has no road.csv: only the scenario's
    // directory can resolve it
    assert!(!Path::new("road.csv").exists());
    let sc = Scenario::load(&file).unwrap();
    assert_eq!(sc.base_dir(), d.join("tests"));
    let signal = Setup::new(&sc).unwrap().signal().unwrap();
    // the file's values, linearly interpolated: d1(0.5 s) = 1 mm, d1(1.5 s) = 1.5 mm; the
    // rear wheel 1.7 m / 1.7 m/s = 1 s later
    let mut v = [0.0; 2];
    signal.eval(1.5, &mut v);
    assert!(
        (v[0] - 1.5e-3).abs() < 1e-15 && (v[1] - 1e-3).abs() < 1e-15,
        "{v:?}"
    );
    assert_eq!(signal.duration(), 2.0);
    // the resolved scenario names the file absolutely
    let text = resolved::resolved_toml(&sc).unwrap();
    let abs = std::fs::canonicalize(d.join("tests/road.csv")).unwrap();
    assert!(
        text.contains(&format!("path = {:?}", abs.display().to_string())),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_scenario_from_a_string_is_relative_to_the_cwd_or_its_given_base_dir() {
    let d = dir("string");
    std::fs::write(d.join("tests/road.csv"), ROAD).unwrap();
    let sc = Scenario::from_toml_str(SCENARIO, "my-road.toml").unwrap();
    assert_eq!(sc.base_dir(), Path::new("."));
    // from the cwd (the package root, without road.csv) the file is missing, named with
    // the path it was looked for at
    let e = Setup::new(&sc).unwrap().signal().err().unwrap().to_string();
    assert!(e.contains("road.csv"), "{e}");
    let sc = sc.with_base_dir(d.join("tests"));
    let signal = Setup::new(&sc).unwrap().signal().unwrap();
    assert_eq!(signal.duration(), 2.0);
    let _ = std::fs::remove_dir_all(&d);
}
