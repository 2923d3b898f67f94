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
fn sweep_cfg(samples: usize) -> dss_nn::scenario::sweep::SweepConfig {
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
