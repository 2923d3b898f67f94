//! The resource estimate of a scenario against hand counts: its items, their keys, their
//! scaling with the sizes that set them, and the checks against `[limits]`.

use dss_nn::scenario::Scenario;
use dss_nn::scenario::limits::{self, Limits, estimate_run, estimate_sweep};

fn paper() -> Scenario {
    Scenario::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml"))
        .unwrap()
}

fn item<'a>(e: &'a limits::Estimate, key: &str) -> &'a limits::Item {
    e.items
        .iter()
        .find(|i| i.key == key)
        .unwrap_or_else(|| panic!("no item {key}: {:?}", e.items))
}

#[test]
fn the_paper_run_is_counted_item_by_item() {
    let sc = paper();
    let e = estimate_run(&sc, Some(20.0));
    // 4 controllers x 20001 samples; 2 excitations, 2 outputs, 2 inputs: 15 trace columns
    // with the running ISE, 8 * 15 = 120 bytes per row, and 200 kB of streaming buffers
    let s = item(&e, "sample_time");
    assert_eq!(s.bytes, 4.0 * (20001.0 * 120.0 + 200e3));
    // RK4 substeps of the rigid-body truth: 600 flop each
    let t = item(&e, "truth.substeps");
    assert_eq!(t.flop, 4.0 * 20001.0 * 8.0 * 600.0);
    assert_eq!(t.bytes, 0.0);
    // one sample of transport delay per run
    assert_eq!(item(&e, "truth.actuator.delay_samples").bytes, 4.0 * 16.0);
    // composite law: 2 x (6 + 2) + 1 = 17 basis functions, p = 34 weights
    let c = item(&e, "nn.composite.taps");
    assert!(c.what.contains("34 weights"), "{}", c.what);
    assert_eq!(
        c.bytes,
        8.0 * (4.0 * 34.0 * 34.0 + 16.0 * (4.0 * 2.0 + 2.0 + 1.0))
    );
    // totals: well inside the defaults, about 1e9 flop (the run takes about 0.5 s)
    assert!(e.bytes() < 100e6, "{}", e.bytes());
    assert!((5e8..5e9).contains(&e.flop()), "{}", e.flop());
    assert!(e.check(&Limits::default()).is_ok());
}

#[test]
fn items_scale_with_the_size_that_sets_them() {
    let sc = paper();
    let base = estimate_run(&sc, Some(20.0));
    let long = estimate_run(&sc, Some(40.0));
    // the samples item comes first; twice the samples (40001 = 2 x 20001 - 1)
    assert_eq!(long.items[0].flop / base.items[0].flop, 40001.0 / 20001.0);
    assert_eq!(
        (long.items[0].bytes - 4.0 * 200e3) / (base.items[0].bytes - 4.0 * 200e3),
        40001.0 / 20001.0
    );
    assert_eq!(long.items[0].key, "signal.duration");
    let mut sub = sc.clone();
    if let dss_nn::truth::TruthConfig::RigidBody(c) = &mut sub.truth {
        c.substeps = 80;
    }
    let e = estimate_run(&sub, Some(20.0));
    assert_eq!(
        item(&e, "truth.substeps").flop,
        10.0 * item(&base, "truth.substeps").flop
    );
    // the blamed key of the sample count: the one further from the paper's value
    let mut fine = sc.clone();
    fine.sample_time = 1e-5;
    let e = estimate_run(&fine, Some(20.0));
    assert_eq!(e.samples.as_ref().unwrap().0, "sample_time");
    // beyond limits.trace_rows the memory is that of the bound, so the bound is its key
    assert_eq!(e.items[0].key, "limits.trace_rows");
    let e = estimate_run(&sc, Some(2000.0));
    assert_eq!(
        e.samples.as_ref().unwrap(),
        &("signal.duration".to_string(), 2_000_001.0)
    );
    assert_eq!(e.items[0].key, "limits.trace_rows");
    // a sweep: the runs' work times the samples, one trace per worker
    let cfg = sweep_cfg(40);
    let one = estimate_sweep(&sc, &cfg, 1);
    let two = estimate_sweep(&sc, &cfg, 2);
    assert_eq!(one.items[0].key, "sweep.samples");
    assert_eq!(one.flop(), two.flop());
    assert!(two.bytes() > one.bytes());
}

/// A `[sweep]` section of `samples` samples over the body mass.
fn sweep_cfg(samples: usize) -> dss_nn::scenario::SweepConfig {
    let text = format!(
        "[sweep]\nsamples = {samples}\n[[sweep.params]]\npath = \"truth.body.mass_scale\"\n\
         uniform = {{ lo = 0.9, hi = 1.1 }}\n"
    );
    Scenario::from_toml_str(&text, "s.toml")
        .unwrap()
        .sweep
        .unwrap()
}

#[test]
fn the_checks_name_the_key_and_the_limit() {
    let mut sc = paper();
    sc.limits = Limits {
        memory_mb: 35.0,
        ..Limits::default()
    };
    // 4 x (20001 x 120 B + 200 kB) = 10.4 MB + 30 MB base > 35 MB
    let e = limits::check_run(&sc).unwrap_err();
    assert_eq!(e.field, "sample_time");
    assert!(
        e.problem.contains("limits.memory_mb") && e.problem.contains("35 MB"),
        "{e}"
    );
    sc.limits.memory_mb = 100.0;
    assert!(limits::check_run(&sc).is_ok());
    sc.limits.work = 1e8;
    let e = limits::check_run(&sc).unwrap_err();
    // the composite law's step (p^3 / 3 + 8 p^2 + filters, p = 34) is the largest item
    assert_eq!(e.field, "nn.composite.taps");
    assert!(e.problem.contains("limits.work"), "{e}");
    // a road file's own duration is checked once it is known: a long test needs work, not
    // memory (the trace is bounded, the time series streams to disk)
    sc.limits = Limits::default();
    let e = limits::check_run_duration(&sc, 1e10).unwrap_err();
    assert!(e.problem.contains("estimated work"), "{e}");
    let long = estimate_run(&sc, Some(3600.0));
    let rows = item(&long, "limits.trace_rows");
    assert_eq!(rows.bytes, 4.0 * (262144.0 * 120.0 + 200e3));
    assert!(long.bytes() < 200e6, "{}", long.bytes());
    // validation runs the same check: the key's line is in the message
    let e =
        Scenario::from_toml_str("name = \"x\"\n[limits]\nmemory_mb = 1\n", "x.toml").unwrap_err();
    assert!(e.to_string().contains("`sample_time`"), "{e}");
    assert!(
        Scenario::from_toml_str("[limits]\nmemory_mb = 0\n", "x.toml")
            .unwrap_err()
            .to_string()
            .contains("x.toml, line 2: `limits.memory_mb`: must be > 0")
    );
}

#[test]
fn the_output_is_counted_per_file_and_refused_beyond_the_limit_or_the_free_space() {
    let sc = paper();
    let e = estimate_run(&sc, Some(20.0));
    // one time series per controller: a header and 20001 rows of t, d1, d2, z1, z2, y, ise
    // (2 each), u, uf (2 each), uf_active: 16 columns of at most 24 bytes
    assert_eq!(e.files.len(), 4);
    let f = e
        .files
        .iter()
        .find(|f| f.what.starts_with("timeseries-lqr.csv"))
        .unwrap();
    assert_eq!(f.key, "sample_time");
    assert_eq!(f.bytes, 20002.0 * 16.0 * 24.0);
    assert_eq!(
        e.disk_bytes(),
        4.0 * 20002.0 * 16.0 * 24.0 + limits::OTHER_FILES_BYTES
    );
    assert!(e.check_disk(&sc.limits, None).is_ok());
    // 80.72 MB against 50 MB free
    let dir = std::path::Path::new("/some/out");
    let err = e.check_disk(&sc.limits, Some((50e6, dir))).unwrap_err();
    assert_eq!(err.field, "sample_time");
    assert!(
        err.problem.contains("80.72 MB")
            && err.problem.contains("50 MB free")
            && err.problem.contains("/some/out"),
        "{err}"
    );
    // beyond the limit: a longer test names the duration
    let mut small = sc.limits.clone();
    small.disk_mb = 70.0;
    let err = e.check_disk(&small, None).unwrap_err();
    assert!(err.problem.contains("exceeds the limit of 70 MB"), "{err}");
    let long = estimate_run(&sc, Some(2000.0));
    let err = long.check(&sc.limits).unwrap_err();
    assert_eq!(err.field, "signal.duration");
    assert!(err.problem.contains("raise `limits.disk_mb`"), "{err}");
    // a sweep writes no time series, only its table: rows of 4 + 3 parameters + 10 + 13
    let sw = Scenario::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-sweep.toml"),
    )
    .unwrap();
    let cfg = sw.sweep.clone().unwrap();
    let e = estimate_sweep(&sw, &cfg, 1);
    assert_eq!(e.files.len(), 1);
    let rows = cfg.samples as f64 * sw.controllers.len() as f64 + 1.0;
    let cols = 4.0 + cfg.params.len() as f64 + 10.0 + 13.0;
    assert_eq!(e.files[0].bytes, 2.0 * rows * cols * 24.0);
    assert_eq!(e.files[0].key, "sweep.samples");
}

#[test]
fn the_wall_time_is_the_work_at_the_measured_rate() {
    let mut sc = paper();
    let e = estimate_run(&sc, Some(20.0));
    assert_eq!(e.wall_s(), e.flop() / limits::FLOP_PER_S);
    // 1.12e9 flop: under a minute, no note, no refusal without a limit
    assert!(e.wall_s() > 1.0 && e.wall_s() < 2.0, "{}", e.wall_s());
    assert_eq!(e.wall_note(), None);
    assert!(limits::check_run(&sc).is_ok());
    let long = estimate_run(&sc, Some(1000.0));
    let note = long.wall_note().unwrap();
    assert!(
        note.contains("about 80 s (5.60e10 flop at 7.00e8 flop/s"),
        "{note}"
    );
    sc.limits.wall_s = Some(1.0);
    let err = limits::check_run(&sc).unwrap_err();
    assert_eq!(err.field, "nn.composite.taps");
    assert!(
        err.problem.contains("estimated wall time 2 s")
            && err.problem.contains("raise `limits.wall_s`"),
        "{err}"
    );
}

#[test]
fn the_new_limits_are_validated_and_serialized_only_when_set() {
    let e = Scenario::from_toml_str("[limits]\ndisk_mb = 0\n", "x.toml").unwrap_err();
    assert!(
        e.to_string().contains("`limits.disk_mb`: must be > 0"),
        "{e}"
    );
    let e = Scenario::from_toml_str("[limits]\nwall_s = -1\n", "x.toml").unwrap_err();
    assert!(
        e.to_string().contains("`limits.wall_s`: must be > 0"),
        "{e}"
    );
    // a non-default section serializes as before unless the new keys are set
    let sc = Scenario::from_toml_str("[limits]\nmemory_mb = 9000\n", "x.toml").unwrap();
    let text = toml::to_string(&sc.limits).unwrap();
    assert!(text.contains("memory_mb") && !text.contains("disk_mb") && !text.contains("wall_s"));
    let sc = Scenario::from_toml_str("[limits]\ndisk_mb = 9000\nwall_s = 60\n", "x.toml").unwrap();
    assert_eq!((sc.limits.disk_mb, sc.limits.wall_s), (9000.0, Some(60.0)));
    let text = toml::to_string(&sc.limits).unwrap();
    assert!(
        text.contains("disk_mb = 9000") && text.contains("wall_s = 60"),
        "{text}"
    );
}
