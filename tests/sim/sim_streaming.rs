//! A run in bounded memory: the streamed time series equals the in-memory one byte for
//! byte, the metrics accumulated while the run ran equal the slice metrics of the full trace
//! bit for bit, the cross-correlation delay matches a direct evaluation of its definition,
//! and a bounded trace keeps the envelope (M4) and the exact running ISE of the full one.

use std::path::Path;

use dss_nn::scenario::Scenario;

use dss_nn::controller::ControllerKind;
use dss_nn::sim::Setup;
use dss_nn::sim::files::{TimeseriesStream, timeseries_csv};
use dss_nn::sim::metrics::{DelayCorrelator, SyncAccumulator, sync_delay, sync_metrics};
use dss_nn::sim::{Quiet, RunMetrics, RunObserver, RunResult, run_controller};

use crate::common;

fn short(seconds: f64, trace_rows: usize) -> Scenario {
    let mut sc = common::scenario("paper.toml");
    if let dss_nn::signal::SignalConfig::Chirp(c) = &mut sc.signal {
        c.duration = seconds;
        c.ramp_time = seconds;
    }
    sc.limits.trace_rows = trace_rows;
    sc
}

fn run(setup: &Setup, kind: ControllerKind, obs: &mut dyn RunObserver) -> RunResult {
    let signal = dss_nn::signal::build_signal(&setup.scenario().signal, Path::new(".")).unwrap();
    let mut truth = setup.truth().unwrap();
    run_controller(setup, kind, truth.as_mut(), signal.as_ref(), obs).unwrap()
}

#[test]
fn the_streamed_time_series_is_the_in_memory_one_byte_for_byte() {
    let setup = Setup::new(&short(1.5, 1 << 18)).unwrap();
    let dir = std::env::temp_dir().join(format!("dss-nn-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cl = &setup.closed_loop();
    let dims = (cl.b_d.ncols(), cl.c.nrows(), cl.b_u.ncols());
    let kind = ControllerKind::LqrNnComposite;
    let mut stream = TimeseriesStream::create(&dir, kind, 1e-3, dims).unwrap();
    let r = run(&setup, kind, &mut stream);
    let file = dir.join("timeseries-lqr-nn-composite.csv");
    let pending = stream.finish().unwrap();
    // not in place before the commit
    assert!(!file.exists());
    pending.commit().unwrap();
    let streamed = std::fs::read_to_string(&file).unwrap();
    assert_eq!(streamed, timeseries_csv(&r).unwrap());
    assert_eq!(streamed.lines().count(), 1502);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_accumulated_metrics_are_the_slice_metrics_bit_for_bit() {
    let setup = Setup::new(&short(3.0, 1 << 18)).unwrap();
    for kind in [ControllerKind::Lqr, ControllerKind::LqrNnEmod] {
        let r = run(&setup, kind, &mut Quiet);
        let got = r.metrics.sync.as_ref().unwrap();
        assert_eq!(r.metrics.samples, 3001);
        assert_eq!(got.len(), 2);
        // the metrics of a trace made elsewhere, from its slices: the same
        let of_trace = RunMetrics::of_trace(&r.trace);
        assert_eq!(of_trace.sync.as_ref().unwrap(), got);
        assert_eq!(of_trace.samples, 3001);
        for (i, g) in got.iter().enumerate() {
            let want = sync_metrics(&r.trace.z1[i], &r.trace.z2[i], 1e-3).unwrap();
            assert_eq!(*g, want, "{kind:?} channel {i}");
            // the delay of the paper's rig (one sample of transport delay, actuator lag) is
            // found inside the window, and the running ISE column ends at the ISE
            let delay = want.delay_s.unwrap();
            assert!((0.0..0.05).contains(&delay), "{delay}");
            let ise_col = *r.trace.ise[i].last().unwrap();
            assert!(
                (ise_col - want.ise).abs() <= 1e-12 * want.ise,
                "{ise_col} {}",
                want.ise
            );
        }
    }
}

/// The delay by its definition, evaluated directly: normalised cross-correlation over the
/// overlap at every lag, parabolic refinement of the largest.
fn direct_delay(z1: &[f64], z2: &[f64], ts: f64, m: usize) -> Option<f64> {
    let n = z1.len();
    let rho = |lag: isize| {
        let pairs: Vec<(f64, f64)> = (0..n as isize)
            .filter(|&k| (0..n as isize).contains(&(k + lag)))
            .map(|k| (z1[k as usize], z2[(k + lag) as usize]))
            .collect();
        let num: f64 = pairs.iter().map(|(a, b)| a * b).sum();
        let e1: f64 = pairs.iter().map(|(a, _)| a * a).sum();
        let e2: f64 = pairs.iter().map(|(_, b)| b * b).sum();
        num / (e1 * e2).sqrt()
    };
    let m = m as isize;
    let v: Vec<f64> = (-m..=m).map(rho).collect();
    let best = (0..v.len()).fold(0, |b, i| if v[i] > v[b] { i } else { b });
    if best == 0 || best + 1 == v.len() {
        return None;
    }
    let (ym, y0, yp) = (v[best - 1], v[best], v[best + 1]);
    let curv = ym - 2.0 * y0 + yp;
    let delta = (0.5 * (ym - yp) / curv).clamp(-0.5, 0.5);
    Some(((best as isize - m) as f64 + delta) * ts)
}

#[test]
fn the_streaming_delay_matches_its_definition() {
    let ts = 1e-3;
    // a damped two-tone signal and a copy delayed by 7.4 samples (band-limited, so the
    // correlation peak is smooth), plus a deterministic wobble
    let f =
        |t: f64| (-(t - 0.6) * (t - 0.6) / 0.08).exp() * (9.0 * t).sin() + 0.3 * (23.0 * t).cos();
    let n = 1200;
    let z1: Vec<f64> = (0..n).map(|k| f(k as f64 * ts)).collect();
    let z2: Vec<f64> = (0..n)
        .map(|k| f((k as f64 - 7.4) * ts) + 1e-3 * ((k * 7919) % 13) as f64)
        .collect();
    let want = direct_delay(&z1, &z2, ts, 100).unwrap();
    let got = sync_delay(&z1, &z2, ts, 0.1).unwrap();
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    assert!((got - 7.4e-3).abs() < 0.2e-3, "{got}");
    // the accumulator of a run (lags of 0.1 s) gives the same delay as the slice function
    let mut acc = SyncAccumulator::new(ts, 1);
    let mut corr = DelayCorrelator::new(100);
    for (a, b) in z1.iter().zip(&z2) {
        acc.push(&[*a], &[*b]);
        corr.push(*a, *b);
    }
    assert_eq!(acc.finish().unwrap()[0].delay_s, Some(got));
    assert_eq!(corr.delay(ts), Some(got));
    // a window wider than the series is cut at len - 1, as the slice function cuts it
    let (few, late) = (&z1[400..700], &z2[400..700]);
    let (a, b) = (
        sync_delay(few, late, ts, 1.0),
        direct_delay(few, late, ts, 299),
    );
    assert_eq!(a.is_some(), b.is_some(), "{a:?} {b:?}");
    if let (Some(a), Some(b)) = (a, b) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
}

#[test]
fn a_bounded_trace_keeps_the_envelope_and_the_running_ise() {
    let full_setup = Setup::new(&short(3.0, 1 << 18)).unwrap();
    let bounded_setup = Setup::new(&short(3.0, 200)).unwrap();
    let kind = ControllerKind::LqrNnEmod;
    let full = run(&full_setup, kind, &mut Quiet);
    let b = run(&bounded_setup, kind, &mut Quiet);
    assert!(full.trace.is_full_rate() && full.trace.len() == 3001);
    // 50 buckets of ceil(3001 / 50) = 61 samples, four rows each (the last bucket has 12)
    assert_eq!(b.trace.decimation, 61);
    assert!(!b.trace.is_full_rate());
    assert_eq!(b.trace.len(), 200);
    // the metrics do not depend on the trace
    assert_eq!(
        b.metrics.sync.as_ref().unwrap(),
        full.metrics.sync.as_ref().unwrap()
    );
    let (ft, bt) = (&full.trace, &b.trace);
    assert_eq!(bt.t[0], 0.0);
    assert_eq!(*bt.t.last().unwrap(), *ft.t.last().unwrap());
    let pairs =
        ft.y.iter()
            .zip(&bt.y)
            .chain(ft.u.iter().zip(&bt.u))
            .chain(ft.ise.iter().zip(&bt.ise));
    for (f, d) in pairs {
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(max(f), max(d));
        assert_eq!(min(f), min(d));
        assert_eq!(f[0], d[0]);
        assert_eq!(f.last(), d.last());
    }
    // every bucket's first row is a sample of the full trace, at its time
    for row in (0..bt.len()).step_by(4) {
        let k = (bt.t[row] / 1e-3).round() as usize;
        assert_eq!(bt.t[row], ft.t[k]);
        assert_eq!(bt.y[0][row], ft.y[0][k]);
        assert_eq!(bt.ise[1][row], ft.ise[1][k]);
    }
    // and the in-memory time series of a bounded trace is refused, not written wrong
    assert!(matches!(
        timeseries_csv(&b),
        Err(dss_nn::io::OutputError::Decimated { decimation: 61, .. })
    ));
}

#[test]
fn a_disk_that_fills_up_stops_the_run_with_an_error_naming_the_file_and_leaves_nothing() {
    let setup = Setup::new(&short(1.5, 1 << 18)).unwrap();
    let dir = std::env::temp_dir().join(format!("dss-nn-stream-full-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cl = &setup.closed_loop();
    let dims = (cl.b_d.ncols(), cl.c.nrows(), cl.b_u.ncols());
    let kind = ControllerKind::Lqr;
    let file = dir.join("timeseries-lqr.csv");
    let signal = dss_nn::signal::build_signal(&setup.scenario().signal, Path::new(".")).unwrap();
    let stream_with = |full: Option<u64>| {
        let sink = full.map(dss_nn::io::atomic::full_disk_after);
        let mut stream =
            TimeseriesStream::create_with(&dir, kind, 1e-3, dims, sink.as_ref()).unwrap();
        let mut truth = setup.truth().unwrap();
        let r = run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut stream);
        (r, stream)
    };
    // the size of the file on a disk with room
    let (r, stream) = stream_with(None);
    assert!(r.is_ok());
    stream.finish().unwrap().commit().unwrap();
    let size = std::fs::metadata(&file).unwrap().len();
    std::fs::remove_file(&file).unwrap();
    assert!(
        size > 140_000,
        "{size} bytes: two chunks of 64 KiB and a rest needed"
    );
    // full after 70 kB: the second chunk does not fit, the stream stops the run
    let (r, stream) = stream_with(Some(70_000));
    assert!(r.is_err(), "the run went on after the disk was full");
    let e = stream.finish().unwrap_err();
    match &e {
        dss_nn::io::OutputError::Io { path, source } => {
            assert_eq!(path, &file);
            assert_eq!(source.raw_os_error(), Some(28), "{source}");
        }
        other => panic!("{other}"),
    }
    assert!(
        e.to_string().starts_with(&format!(
            "writing {}: No space left on device",
            file.display()
        )),
        "{e}"
    );
    // the stream is gone with its temporary file
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    // room for all but the last 10 bytes: the run completes, the sync before the commit fails
    let (r, stream) = stream_with(Some(size - 10));
    assert!(r.is_ok());
    let mut pending = stream.finish().unwrap();
    let e = pending.sync().unwrap_err();
    assert!(
        e.to_string().contains("timeseries-lqr.csv: No space left"),
        "{e}"
    );
    drop(pending);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}
