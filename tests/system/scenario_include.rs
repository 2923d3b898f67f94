//! `include = "base.toml"` (scenario::include): the including file's keys win (tables merge
//! key by key), `name` is never inherited, nested includes resolve relative to each file,
//! cycles and missing files are refused naming `include`.

use std::path::{Path, PathBuf};

use dss_nn::scenario::{ControllerKind, PlantKind, Scenario};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-include-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("sub")).unwrap();
    d
}

fn write(d: &Path, file: &str, text: &str) -> PathBuf {
    let p = d.join(file);
    std::fs::write(&p, text).unwrap();
    p
}

fn msd_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/msd.toml")).unwrap()
}

#[test]
fn the_including_file_wins_and_name_is_not_inherited() {
    let d = dir("order");
    write(&d, "sub/base.toml", &msd_text());
    let child = write(
        &d,
        "child.toml",
        "include = \"sub/base.toml\"\ncontrollers = [\"lqr\"]\n[design]\nlqr_r = 0.02\n",
    );
    let sc = Scenario::load(&child).unwrap();
    let base = Scenario::load(&d.join("sub/base.toml")).unwrap();
    assert_eq!(
        sc.name, "child",
        "named after its own file, not the base's `msd`"
    );
    assert_eq!(base.name, "msd");
    assert_eq!(sc.plant, PlantKind::Tf);
    assert_eq!(sc.design.lqr_r, 0.02);
    // the rest of [design] merged from the base, not reset to defaults
    assert_eq!(sc.design.lqr_q, base.design.lqr_q);
    assert_eq!(sc.controllers, vec![ControllerKind::Lqr]);
    assert_eq!(sc.tf, base.tf);
    assert_eq!(sc.signal, base.signal);
    // nested: a grandchild in sub/ including ../child.toml (relative to its own file)
    let grand = write(
        &d,
        "sub/grand.toml",
        "include = \"../child.toml\"\nname = \"grand\"\n[design]\nkalman_rn = 0.5\n",
    );
    let g = Scenario::load(&grand).unwrap();
    assert_eq!(g.name, "grand");
    assert_eq!((g.design.lqr_r, g.design.kalman_rn), (0.02, 0.5));
    assert_eq!(g.controllers, vec![ControllerKind::Lqr]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn cycles_missing_files_and_bad_values_are_refused() {
    let d = dir("errors");
    let a = write(&d, "a.toml", "include = \"b.toml\"\n");
    write(&d, "b.toml", "include = \"a.toml\"\n");
    let e = Scenario::load(&a).unwrap_err().to_string();
    assert!(e.contains("`include`") && e.contains("cycle"), "{e}");
    let m = write(&d, "m.toml", "include = \"missing.toml\"\n");
    let e = Scenario::load(&m).unwrap_err().to_string();
    assert!(e.contains("`include`") && e.contains("missing.toml"), "{e}");
    let n = write(&d, "n.toml", "include = 3\n");
    let e = Scenario::load(&n).unwrap_err().to_string();
    assert!(e.contains("`include`") && e.contains("string"), "{e}");
    // a bad value from the including file is named with its key, as without include
    write(&d, "base.toml", &msd_text());
    let v = write(
        &d,
        "v.toml",
        "include = \"base.toml\"\n[design]\nlqr_r = -1.0\n",
    );
    let e = Scenario::load(&v).unwrap_err().to_string();
    assert!(
        e.contains("`design.lqr_r`") && e.contains("must be > 0"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
