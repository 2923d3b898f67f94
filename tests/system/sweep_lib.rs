//! Robustness sweeps through the library: a sweep equals the individual runs of its sampled
//! scenarios, the draws follow their distributions, failed/diverged samples are recorded,
//! configuration errors name the path, and the summary statistics match hand computations.

use std::path::Path;

use dss_nn::scenario::{NormalDist, SweepConfig};
use dss_nn::scenario::{Scenario, ScenarioError};
use dss_nn::signal::{SignalConfig, build_signal};
use dss_nn::sim::Setup;
use dss_nn::sim::SummaryRow;
use dss_nn::sim::files::summarize;
use dss_nn::sim::{Quiet, run_controller};
use dss_nn::sweep::{SampleStatus, SweepRow, SweepTable};
use dss_nn::sweep::{Shard, run_sweep};
use dss_nn::truth::TruthConfig;

/// configs/paper-sweep.toml with a 2 s chirp (same ramp slope shape, fewer samples to run).
fn short_sweep(samples: usize) -> Scenario {
    let mut sc = Scenario::load(Path::new("configs/paper-sweep.toml")).unwrap();
    if let SignalConfig::Chirp(c) = &mut sc.signal {
        c.duration = 2.0;
        c.ramp_time = 2.0;
    }
    sc.sweep.as_mut().unwrap().samples = samples;
    sc.validate().unwrap();
    sc
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn sweep(sc: &Scenario, shard: Shard, threads: usize) -> SweepTable {
    let setup = Setup::new(sc).unwrap();
    let cfg = sc.sweep.clone().unwrap();
    pool(threads)
        .install(|| run_sweep(&setup, &cfg, shard, &|| {}))
        .unwrap()
}

#[test]
fn sweep_rows_equal_individual_runs_of_the_sampled_scenarios() {
    let sc = short_sweep(4);
    let table = sweep(&sc, Shard::ALL, 2);
    let cfg = sc.sweep.clone().unwrap();
    let nc = sc.controllers.len();
    assert_eq!(table.rows.len(), 4 * nc);
    for k in 0..4 {
        let (draws, sampled) = cfg.sample(&sc, k);
        let sk = sampled.unwrap();
        assert!(sk.sweep.is_none());
        // The draws landed where the paths say.
        let TruthConfig::RigidBody(rb) = &sk.truth else {
            panic!("rigid-body truth expected")
        };
        assert_eq!(rb.body.mass_scale, draws[0]);
        assert_eq!(rb.actuator.gain.unwrap()[1], draws[9]);
        assert_eq!(rb.actuator.delay_samples as f64, draws[13]);
        assert_eq!(sk.sensors.lvdt_noise_std, 2e-6 * draws[14]);
        // An independent run: its own design, truth and signal, as `dss-nn run` does.
        let setup = Setup::new(&sk).unwrap();
        let signal = build_signal(&sk.signal, Path::new("configs")).unwrap();
        let mut truth = setup.truth_of(&sk).unwrap();
        for (ci, &c) in sk.controllers.iter().enumerate() {
            let r = run_controller(&setup, c, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap();
            let row = &table.rows[nc * k + ci];
            assert_eq!((row.sample, row.controller.as_str()), (k, c.id()));
            assert_eq!(row.values, draws);
            assert_eq!(row.status, SampleStatus::Ok, "{}", row.detail);
            let s = summarize(&r).unwrap();
            // Exact equality: the same arithmetic in the same order.
            assert_eq!(row.metrics, s.metrics(), "sample {k} {}", c.id());
        }
    }
}

#[test]
fn thread_count_and_sharding_do_not_change_rows() {
    let sc = short_sweep(5);
    let one = sweep(&sc, Shard::ALL, 1);
    let two = sweep(&sc, Shard::ALL, 2);
    assert_eq!(one, two);
    assert_eq!(one.to_csv().unwrap(), two.to_csv().unwrap());
    let s2 = sweep(&sc, Shard { index: 2, count: 2 }, 1);
    let samples: Vec<usize> = s2.rows.iter().map(|r| r.sample).collect();
    let nc = sc.controllers.len();
    let want: Vec<usize> = [1, 3]
        .iter()
        .flat_map(|&k| std::iter::repeat_n(k, nc))
        .collect();
    assert_eq!(samples, want);
    for r in &s2.rows {
        let full = one
            .rows
            .iter()
            .find(|q| q.sample == r.sample && q.controller == r.controller)
            .unwrap();
        assert_eq!(r, full);
    }
}

#[test]
fn csv_round_trip_is_exact() {
    let sc = short_sweep(2);
    let t = sweep(&sc, Shard::ALL, 2);
    let text = t.to_csv().unwrap();
    let back = SweepTable::from_csv(&text, &t.controllers, Path::new("mem")).unwrap();
    assert_eq!(back, t);
    assert_eq!(back.to_csv().unwrap(), text);
}

#[test]
fn failed_and_diverged_samples_are_recorded_without_nan() {
    let mut sc = short_sweep(8);
    // N(1, 1) untruncated: some draws make the mass scale <= 0, an invalid scenario.
    let cfg = sc.sweep.as_mut().unwrap();
    cfg.params[0].uniform = None;
    cfg.params[0].normal = Some(NormalDist {
        mean: 1.0,
        std: 1.0,
        lo: None,
        hi: None,
    });
    // A tiny weight bound makes every NN run diverge within the first samples.
    sc.nn.weight_bound = 1e-9;
    sc.validate().unwrap();
    let t = sweep(&sc, Shard::ALL, 2);
    let cfg = sc.sweep.clone().unwrap();
    let bad: Vec<usize> = (0..8).filter(|&k| cfg.draw(k)[0] <= 0.0).collect();
    assert!(!bad.is_empty() && bad.len() < 8, "seed gives {bad:?}");
    let n_metrics = SummaryRow::metric_columns(2, false).len();
    for r in &t.rows {
        if bad.contains(&r.sample) {
            assert_eq!(r.status, SampleStatus::Failed);
            assert!(r.detail.contains("truth.body.mass_scale"), "{}", r.detail);
        } else if r.controller == "lqr" {
            assert_eq!(r.status, SampleStatus::Ok, "{}", r.detail);
        } else {
            assert_eq!(r.status, SampleStatus::Diverged);
            assert!(r.detail.contains("NN compensator"), "{}", r.detail);
        }
        if r.status != SampleStatus::Ok {
            assert_eq!(r.metrics, vec![None; n_metrics]);
        }
    }
    let text = t.to_csv().unwrap();
    assert!(!text.contains("NaN") && !text.contains("inf"));
    let s = t.summary();
    assert_eq!(s[0].failed, bad.len());
    assert_eq!(s[0].ok, 8 - bad.len());
    assert_eq!(s[1].diverged, 8 - bad.len());
    assert_eq!(s[1].wins_vs_lqr, Some(0));
    assert_eq!(s[1].median_ise_total, None);
}

fn row(sample: usize, c: &str, ise: Option<f64>) -> SweepRow {
    let n = SummaryRow::metric_columns(1, false).len();
    let mut metrics = vec![None; n];
    if let Some(v) = ise {
        metrics[0] = Some(v);
        metrics[1] = Some(v);
    }
    SweepRow {
        sample,
        controller: c.into(),
        values: vec![],
        status: if ise.is_some() {
            SampleStatus::Ok
        } else {
            SampleStatus::Diverged
        },
        metrics,
        detail: String::new(),
    }
}

#[test]
fn summary_statistics_by_hand() {
    // lqr: 4, 1, 2, (diverged), 8;  nn: 2, 2, 3, 5, 16
    let lqr = [Some(4.0), Some(1.0), Some(2.0), None, Some(8.0)];
    let nn = [2.0, 2.0, 3.0, 5.0, 16.0];
    let mut rows = Vec::new();
    for k in 0..5 {
        rows.push(row(k, "lqr", lqr[k]));
        rows.push(row(k, "nn", Some(nn[k])));
    }
    let t = SweepTable {
        columns: vec![],
        n_outputs: 1,
        criteria: false,
        controllers: vec!["lqr".into(), "nn".into()],
        rows,
    };
    let s = t.summary();
    // lqr ok sorted [1, 2, 4, 8]: median h = 1.5 -> 3; p90 h = 2.7 -> 4 + 0.7 * 4 = 6.8.
    assert_eq!(s[0].ok, 4);
    assert_eq!(s[0].diverged, 1);
    assert_eq!(s[0].median_ise_total, Some(3.0));
    assert!((s[0].p90_ise_total.unwrap() - 6.8).abs() < 1e-12);
    assert_eq!(s[0].worst_ise_total, Some(8.0));
    assert_eq!(s[0].wins_vs_lqr, None);
    // nn sorted [2, 2, 3, 5, 16]: median 3, p90 h = 3.6 -> 5 + 0.6 * 11 = 11.6.
    assert_eq!(s[1].median_ise_total, Some(3.0));
    assert!((s[1].p90_ise_total.unwrap() - 11.6).abs() < 1e-12);
    assert_eq!(s[1].worst_ise_total, Some(16.0));
    // wins: k0 (2 < 4), k3 (lqr diverged); losses k1, k2 (2 < 2 is not a win), k4.
    assert_eq!(s[1].wins_vs_lqr, Some(2));
    assert_eq!(s[1].win_rate_vs_lqr, Some(0.4));
    // ratios over both-ok samples k0, k1, k2, k4: 2/4, 2/1, 3/2, 16/8 -> sorted
    // [0.5, 1.5, 2, 2], median 1.75.
    assert_eq!(s[1].median_ise_ratio_vs_lqr, Some(1.75));
}

#[test]
fn draws_follow_their_distributions() {
    let sc = short_sweep(1);
    let cfg: SweepConfig = sc.sweep.clone().unwrap();
    let n = 4000;
    let draws: Vec<Vec<f64>> = (0..n).map(|k| cfg.draw(k)).collect();
    // Depends only on (seed, k).
    assert_eq!(cfg.draw(17), draws[17]);
    let mut other = cfg.clone();
    other.samples = 3;
    assert_eq!(other.draw(17), draws[17]);
    other.seed += 1;
    assert_ne!(other.draw(17), draws[17]);
    // U(0.9, 1.3): mean 1.1, sd 0.4 / sqrt(12); the sample mean is within 4 standard errors.
    let m: f64 = draws.iter().map(|d| d[0]).sum::<f64>() / n as f64;
    let se = 0.4 / 12f64.sqrt() / (n as f64).sqrt();
    assert!((m - 1.1).abs() < 4.0 * se, "mean {m}");
    assert!(draws.iter().all(|d| (0.9..1.3).contains(&d[0])));
    // choice {0, 1, 2}: each about n / 3 (binomial sd sqrt(n 2/9) = 42); within 4 sd.
    for v in 0..3 {
        let c = draws.iter().filter(|d| d[13] == v as f64).count();
        assert!((c as f64 - n as f64 / 3.0).abs() < 4.0 * 42.2, "{v}: {c}");
    }
    // Integer uniform 1..=1e6 gives integers in range.
    assert!(
        draws
            .iter()
            .all(|d| d[16].fract() == 0.0 && (1.0..=1e6).contains(&d[16]))
    );
    // A truncated normal stays within its bounds and has the truncated mean: N(0, 1) on
    // [0, 1] has mean (phi(0) - phi(1)) / (Phi(1) - Phi(0)) = 0.459862.
    let mut t = cfg.clone();
    t.params[0].uniform = None;
    t.params[0].normal = Some(NormalDist {
        mean: 0.0,
        std: 1.0,
        lo: Some(0.0),
        hi: Some(1.0),
    });
    let x: Vec<f64> = (0..n).map(|k| t.draw(k)[0]).collect();
    assert!(x.iter().all(|v| (0.0..=1.0).contains(v)));
    let m = x.iter().sum::<f64>() / n as f64;
    // sd of the truncated distribution is about 0.28.
    assert!(
        (m - 0.459862).abs() < 4.0 * 0.28 / (n as f64).sqrt(),
        "mean {m}"
    );
}

fn invalid(extra: &str) -> (String, String) {
    let text = format!("[sweep]\nsamples = 3\nseed = 1\n{extra}\n",);
    match Scenario::from_toml_str(&text, "test.toml") {
        Err(ScenarioError::Invalid { error, .. }) => (error.field, error.problem),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn unknown_and_invalid_parameter_paths_are_config_errors() {
    let (f, p) =
        invalid("[[sweep.params]]\npath = \"truth.body.mas_scale\"\nuniform = { lo = 1, hi = 2 }");
    assert_eq!(f, "sweep.params[0].path");
    assert!(
        p.contains("unknown parameter path `truth.body.mas_scale`"),
        "{p}"
    );
    assert!(
        p.contains("truth.body.mass_scale"),
        "lists the known paths: {p}"
    );

    let (f, p) = invalid(
        "[[sweep.params]]\npath = \"truth.actuator.gain[2]\"\nuniform = { lo = 1, hi = 2 }",
    );
    assert_eq!(f, "sweep.params[0].path");
    assert!(p.contains("channel index 2 out of range"), "{p}");

    let (_, p) = invalid("[[sweep.params]]\npath = \"truth..gain\"\nuniform = { lo = 1, hi = 2 }");
    assert!(p.contains("malformed path"), "{p}");

    let (_, p) = invalid(
        "[[sweep.params]]\npath = \"truth.body.mass_scale[0]\"\nuniform = { lo = 1, hi = 2 }",
    );
    assert!(p.contains("scalar and takes no index"), "{p}");

    let (_, p) = invalid(
        "[[sweep.params]]\npath = \"truth.actuator.velocity_limit\"\nuniform = { lo = 1, hi = 2 }",
    );
    assert!(p.contains("not set in the scenario"), "{p}");

    let (f, p) = invalid("[[sweep.params]]\npath = \"truth.body.mass_scale\"");
    assert_eq!(f, "sweep.params[0]");
    assert!(p.contains("exactly one distribution"), "{p}");

    let (_, p) = invalid(
        "[[sweep.params]]\npath = \"truth.strut.damping_scale\"\nuniform = { lo = 1, hi = 2 }\n\
         [[sweep.params]]\npath = \"truth.strut.damping_scale[1]\"\nuniform = { lo = 1, hi = 2 }",
    );
    assert!(p.contains("overlaps"), "{p}");

    let (f, p) = invalid(
        "[[sweep.params]]\npath = \"truth.actuator.delay_samples\"\nrelative = true\nchoice = [1, 2]",
    );
    assert_eq!(f, "sweep.params[0].relative");
    assert!(p.contains("integer"), "{p}");

    let (_, p) =
        invalid("[[sweep.params]]\npath = \"truth.actuator.delay_samples\"\nchoice = [1, 1.5]");
    assert!(p.contains("integer"), "{p}");

    let (_, p) =
        invalid("[[sweep.params]]\npath = \"truth.body.mass_scale\"\nuniform = { lo = 2, hi = 1 }");
    assert!(p.contains("below lo"), "{p}");

    let (_, p) = invalid(
        "[[sweep.params]]\npath = \"truth.body.mass_scale\"\nnormal = { mean = 1, std = 0.1, lo = 1.1 }",
    );
    assert!(p.contains("must contain the mean"), "{p}");

    // The body paths do not exist for the paper-linear truth.
    let text = "[truth]\nmodel = \"paper-linear\"\n[sweep]\nsamples = 2\n[[sweep.params]]\n\
                path = \"truth.body.mass_scale\"\nuniform = { lo = 1, hi = 2 }\n";
    match Scenario::from_toml_str(text, "t.toml") {
        Err(ScenarioError::Invalid { error, .. }) => {
            assert!(
                error.problem.contains("truth model `paper-linear`"),
                "{}",
                error.problem
            )
        }
        other => panic!("{other:?}"),
    }
    // A zero sample count.
    match Scenario::from_toml_str("[sweep]\nsamples = 0\n", "t.toml") {
        Err(ScenarioError::Invalid { error, .. }) => assert_eq!(error.field, "sweep.samples"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_shard_specs_are_rejected_clearly() {
    let e = |s: &str| s.parse::<Shard>().unwrap_err();
    assert!(e("0/3").contains("numbered from 1"), "{}", e("0/3"));
    assert!(
        e("4/3").contains("index 4 exceeds the shard count 3"),
        "{}",
        e("4/3")
    );
    assert!(e("x/y").contains("expected `i/n`"), "{}", e("x/y"));
    assert!(e("3").contains("expected `i/n`"));
    assert!(e("1/0").contains("must be >= 1"));
    assert!(e("-1/3").contains("expected `i/n`"));
    assert_eq!("2/3".parse::<Shard>(), Ok(Shard { index: 2, count: 3 }));
    assert_eq!(Shard { index: 2, count: 3 }.to_string(), "2/3");
}

#[test]
fn a_stopped_sweep_returns_and_reports_only_finished_samples() {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicBool, Ordering};
    // one worker, 6 samples; the stop flag is raised when the second sample is reported
    let sc = short_sweep(6);
    let setup = Setup::new(&sc).unwrap();
    let cfg = sc.sweep.clone().unwrap();
    let stop = AtomicBool::new(false);
    let reported = Mutex::new(Vec::new());
    let rows = pool(1)
        .install(|| {
            dss_nn::sweep::run_samples_until(
                &setup,
                &cfg,
                &[0, 1, 2, 3, 4, 5],
                &|k, _| {
                    let mut r = reported.lock().unwrap();
                    r.push(k);
                    if r.len() == 2 {
                        stop.store(true, Ordering::SeqCst);
                    }
                },
                &|| stop.load(Ordering::SeqCst),
            )
        })
        .unwrap();
    let reported = reported.into_inner().unwrap();
    assert_eq!(reported, [0, 1]);
    let samples: Vec<usize> = rows.iter().map(|r| r.sample).collect();
    let n_ctrl = sc.controllers.len();
    assert_eq!(samples.len(), 2 * n_ctrl);
    assert!(samples[..n_ctrl].iter().all(|&k| k == 0));
    assert!(samples[n_ctrl..].iter().all(|&k| k == 1));
    // the finished samples are those of an uninterrupted sweep
    let full = sweep(&sc, Shard::ALL, 1);
    assert_eq!(rows, full.rows[..2 * n_ctrl]);

    // a stop raised while a sample simulates interrupts it: not returned, not reported
    let polls = std::sync::atomic::AtomicUsize::new(0);
    let none = pool(1)
        .install(|| {
            dss_nn::sweep::run_samples_until(
                &setup,
                &cfg,
                &[0, 1],
                &|k, _| panic!("sample {k} reported"),
                &|| polls.fetch_add(1, Ordering::SeqCst) > 3,
            )
        })
        .unwrap();
    assert!(none.is_empty());
}
