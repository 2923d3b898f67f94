//! `include = "base.toml"` (scenario::include): the including file's keys win (tables merge
//! key by key), `name` is never inherited, nested includes resolve relative to each file,
//! cycles and missing files are refused naming `include`.

use std::path::{Path, PathBuf};

use dss_nn::controller::ControllerKind;
use dss_nn::design::DesignMethod;
use dss_nn::model::PlantKind;
use dss_nn::scenario::Scenario;
use dss_nn::signal::SignalConfig;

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

#[test]
fn a_table_of_another_variant_replaces_the_included_one() {
    let d = dir("variant");
    write(
        &d,
        "base.toml",
        "[signal]\nkind = \"chirp\"\namplitude = 1e-3\nf0_hz = 5.0\n",
    );
    // another kind: the chirp's keys are not merged in (they would be unknown keys of a sine)
    let s = write(
        &d,
        "sine.toml",
        "include = \"base.toml\"\n[signal]\nkind = \"sine\"\nfrequency_hz = 3.0\n",
    );
    let sc = Scenario::load(&s).unwrap();
    let SignalConfig::Sine(c) = &sc.signal else {
        panic!("{:?}", sc.signal)
    };
    assert_eq!(
        (c.frequency_hz, c.amplitude),
        (3.0, 2.5e-3),
        "the sine's default amplitude"
    );
    // the same kind, or no kind on top: merged key by key
    let c2 = write(
        &d,
        "same.toml",
        "include = \"base.toml\"\n[signal]\nf0_hz = 7.0\n",
    );
    let SignalConfig::Chirp(c) = Scenario::load(&c2).unwrap().signal else {
        panic!()
    };
    assert_eq!((c.f0_hz, c.amplitude), (7.0, 1e-3));
    let _ = std::fs::remove_dir_all(&d);
}

/// The configs that include `paper.toml` are it with only their differences: the values the
/// copies they replaced had (checked key by key against `paper.toml` here).
#[test]
fn shipped_configs_include_paper_toml_with_their_differences() {
    let cfg = |f: &str| {
        Scenario::load(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("configs")
                .join(f),
        )
        .unwrap()
    };
    let paper = cfg("paper.toml");
    let same_but = |mut sc: Scenario, f: &dyn Fn(&mut Scenario)| {
        f(&mut sc);
        sc.name = paper.name.clone();
        sc.description = paper.description.clone();
        sc.sweep = None;
        assert_eq!(sc, paper);
    };
    let sweep = cfg("paper-sweep.toml");
    assert_eq!(sweep.name, "paper-sweep");
    let s = sweep.sweep.clone().unwrap();
    assert_eq!((s.samples, s.seed, s.params.len()), (40, 2024, 17));
    same_but(sweep.clone(), &|_| {});
    let sd = cfg("paper-sweep-discrete.toml");
    assert_eq!(sd.sweep, sweep.sweep);
    assert_eq!(
        (sd.design.method, sd.design.delay_samples),
        (DesignMethod::Discrete, 1)
    );
    same_but(sd, &|sc| sc.design = paper.design.clone());
    let pd = cfg("paper-discrete.toml");
    assert_eq!(
        (pd.design.method, pd.design.delay_samples),
        (DesignMethod::Discrete, 1)
    );
    same_but(pd, &|sc| sc.design = paper.design.clone());
    let long = cfg("paper-60s.toml");
    let SignalConfig::Chirp(c) = &long.signal else {
        panic!()
    };
    assert_eq!((c.duration, c.ramp_time, c.f0_hz), (60.0, 60.0, 10.0));
    same_but(long, &|sc| sc.signal = paper.signal.clone());
    let up = cfg("upchirp.toml");
    let SignalConfig::Chirp(c) = &up.signal else {
        panic!()
    };
    assert_eq!((c.f0_hz, c.f1_hz, c.duration), (2.0, 10.0, 20.0));
    assert_eq!(up.nn.composite.rate_scale, 6.4);
    same_but(up, &|sc| {
        sc.signal = paper.signal.clone();
        sc.nn.composite.rate_scale = paper.nn.composite.rate_scale;
    });
    let road = cfg("road.toml");
    assert!(
        matches!(road.signal, SignalConfig::RoadIso8608(_)),
        "{:?}",
        road.signal
    );
    assert_eq!(road.nn.composite.rate_scale, 15.0);
    same_but(road, &|sc| {
        sc.signal = paper.signal.clone();
        sc.nn.composite.input_scale = paper.nn.composite.input_scale;
        sc.nn.composite.rate_scale = paper.nn.composite.rate_scale;
    });
}
