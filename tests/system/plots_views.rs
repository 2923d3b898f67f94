//! The views of a run (`plot::views`): synchronization, excitation and error spectrum, built
//! from synthetic runs with known signals and rendered to SVG: titles, axis labels and units,
//! curve counts and colours, axis ranges, the spectral peak at the known frequency.

use dss_nn::controller::ControllerKind;
use dss_nn::plot::controller_style;
use dss_nn::plot::{
    MAX_PATH_POINTS, error_spectrum_figure, excitation_figure, spectrum_note, sync_figure,
    thinned_path, view_figures,
};
use dss_nn::signal::ExcitationQuantity;
use dss_nn::sim::WelchAccumulator;
use dss_nn::sim::{RunMetrics, RunResult, RunStatus, Trace};

const TS: f64 = 1e-3;

/// A run of `n` samples: d_i = 2 mm sin(2π 2 t + i), z1 = d, z2 = 0.9 z1 plus a 37 Hz error
/// of 0.1 mm on channel 1 (a 60 Hz one on channel 2); y = z1 - z2.
fn synthetic(controller: ControllerKind, n: usize, with_spectrum: bool) -> RunResult {
    let mut tr = Trace::with_channels(TS, 2, 2, 2, n);
    let mut welch = WelchAccumulator::for_run(TS, 2, n);
    for k in 0..n {
        let t = k as f64 * TS;
        tr.t.push(t);
        let mut y = [0.0; 2];
        for i in 0..2 {
            let d = 2e-3 * (2.0 * std::f64::consts::PI * 2.0 * t + i as f64).sin();
            let f = [37.0, 60.0][i];
            let z2 = 0.9 * d + 1e-4 * (2.0 * std::f64::consts::PI * f * t).sin();
            tr.d[i].push(d);
            tr.z1[i].push(d);
            tr.z2[i].push(z2);
            y[i] = d - z2;
            tr.y[i].push(y[i]);
            tr.u[i].push(0.0);
            tr.uf[i].push(0.0);
        }
        if let Some(w) = welch.as_mut() {
            w.push(&y);
        }
    }
    RunResult {
        controller,
        status: RunStatus::Completed,
        metrics: RunMetrics::of_trace(&tr),
        trace: tr,
        nn: None,
        spectrum: if with_spectrum {
            welch.and_then(|w| w.spectrum())
        } else {
            None
        },
        adaptation: None,
    }
}

/// The contents of the `<text>` elements of an SVG.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .map(|s| {
            let body = &s[s.find('>').unwrap() + 1..];
            body[..body.find("</text>").unwrap()].trim().to_string()
        })
        .collect()
}

fn hex((r, g, b): (u8, u8, u8)) -> String {
    format!("stroke=\"#{r:02X}{g:02X}{b:02X}\"")
}

#[test]
fn views_sync_figure_overlays_z1_z2_and_plots_z2_against_z1() {
    let r = synthetic(ControllerKind::LqrNnEmod, 20_001, true);
    let fig = sync_figure(&r);
    assert_eq!((fig.rows, fig.cols, fig.panels.len()), (2, 2, 4));
    // one symmetric mm axis for every panel: 5 % above the largest |z1|, |z2| (2 mm)
    let zmax = r
        .trace
        .z1
        .iter()
        .chain(&r.trace.z2)
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((zmax - 2e-3).abs() < 1e-8);
    for p in &fig.panels {
        assert!(p.y.lo == -p.y.hi && (p.y.hi - 1.05e3 * zmax).abs() < 1e-12);
    }
    let (color, _) = controller_style(ControllerKind::LqrNnEmod);
    // left: z1 dashed grey and z2 in the controller's colour over 0..20 s
    let left = &fig.panels[0];
    assert_eq!((left.x.lo, left.x.hi), (0.0, 20.0));
    assert_eq!(left.curves.len(), 2);
    assert!(left.curves[0].dashed && left.curves[0].color != color);
    assert!(!left.curves[1].dashed && left.curves[1].color == color);
    assert_eq!(left.curves[1].points.len(), 20_001);
    assert!((left.curves[1].points[250].1 - 1e3 * r.trace.z2[0][250]).abs() < 1e-12);
    // right: the same mm axis on x and y, the 45° line corner to corner, the thinned path
    let right = &fig.panels[1];
    assert_eq!(right.x, right.y);
    assert_eq!(
        right.curves[0].points,
        vec![(right.x.lo, right.x.lo), (right.x.hi, right.x.hi)]
    );
    let path = &right.curves[1].points;
    assert!(path.len() <= MAX_PATH_POINTS + 1 && path.len() >= MAX_PATH_POINTS / 2);
    assert_eq!(path[0], (1e3 * r.trace.z1[0][0], 1e3 * r.trace.z2[0][0]));
    assert_eq!(
        *path.last().unwrap(),
        (1e3 * r.trace.z1[0][20_000], 1e3 * r.trace.z2[0][20_000])
    );
    // z2 = 0.9 z1 + 0.1 mm sin: every point within 0.1 mm + 10 % of the 45° line
    assert!(path.iter().all(|(a, b)| (b - 0.9 * a).abs() <= 0.1 + 1e-12));

    let svg = fig.render_svg().unwrap();
    let t = texts(&svg);
    for want in [
        "Synchronization, LQR + NN, law (18) (Theorem 1)",
        "(a) z₁,₁ and z₂,₁ over time",
        "(b) z₂,₁ against z₁,₁ (dashed: perfect synchronization)",
        "(d) z₂,₂ against z₁,₂ (dashed: perfect synchronization)",
        "numerical substructure z₁,₂ (mm)",
        "physical substructure z₂,₁ (mm)",
        "z₁,₂, z₂,₂ (mm)",
        "time t (s)",
        "measured z₂ (physical substructure), lqr-nn-emod",
    ] {
        assert!(t.iter().any(|s| s == want), "missing '{want}' in {t:?}");
    }
    assert!(svg.contains(&hex(color)));
}

#[test]
fn views_thinned_path_keeps_ends_and_bounds_the_points() {
    let a: Vec<f64> = (0..10_001).map(|k| k as f64).collect();
    let p = thinned_path(&a, &a, 2.0);
    assert_eq!(p.len(), 3335); // every 3rd of 10 001 points: 0, 3, ..., 9999, then 10 000
    assert_eq!(p[1], (6.0, 6.0));
    assert_eq!(*p.last().unwrap(), (20_000.0, 20_000.0));
    assert_eq!(thinned_path(&a[..5], &a[..3], 1.0).len(), 3);
    assert!(thinned_path(&[], &[], 1.0).is_empty());
}

#[test]
fn views_excitation_in_mm_or_m_per_s2() {
    let r = synthetic(ControllerKind::Lqr, 2001, true);
    let fig =
        excitation_figure(std::slice::from_ref(&r), ExcitationQuantity::Displacement).unwrap();
    assert_eq!((fig.rows, fig.panels.len()), (2, 2));
    let p = &fig.panels[1];
    assert_eq!(p.y_label, "d_{2} (mm)");
    assert_eq!(p.curves.len(), 1);
    let peak = p.curves[0]
        .points
        .iter()
        .fold(0.0f64, |m, q| m.max(q.1.abs()));
    assert!((peak - 2.0).abs() < 1e-3, "{peak}");
    assert!(
        p.title.starts_with("(b) excitation d_{2} (peak 2.000"),
        "{}",
        p.title
    );
    let dmax = r
        .trace
        .d
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((p.y.hi - 1.05e3 * dmax).abs() < 1e-12 && p.y.lo == -p.y.hi);
    let svg = fig.render_svg().unwrap();
    let t = texts(&svg);
    assert!(
        t.iter()
            .any(|s| s == "Excitation d (displacement), the same for every controller")
    );
    assert!(t.iter().any(|s| s == "d₁ (mm)"));
    let acc =
        excitation_figure(std::slice::from_ref(&r), ExcitationQuantity::Acceleration).unwrap();
    assert_eq!(acc.panels[0].y_label, "d_{1} (m/s²)");
    assert!((acc.panels[0].y.hi - 2e-3 * 1.05).abs() < 1e-9);
    assert!(excitation_figure(&[], ExcitationQuantity::Displacement).is_none());
}

#[test]
fn views_error_spectrum_is_log_log_with_the_peak_at_the_error_frequency() {
    let runs = [
        synthetic(ControllerKind::Lqr, 20_001, true),
        synthetic(ControllerKind::LqrNnParamError, 20_001, true),
        synthetic(ControllerKind::PiLead, 20_001, false),
    ];
    let fig = error_spectrum_figure(&runs).unwrap();
    assert_eq!((fig.rows, fig.panels.len()), (2, 2));
    // 20 001 samples at 1 ms: n = 2048, df = 0.488 Hz, 18 segments, up to 500 Hz
    let df = 1.0 / (2048.0 * TS);
    assert!(fig.title.contains("2048 samples per segment") && fig.title.contains("18 segments"));
    assert_eq!(fig.legend.len(), 2, "only the runs with a spectrum");
    for (i, p) in fig.panels.iter().enumerate() {
        assert!(p.x.log && p.y.log);
        assert!((p.x.lo - df).abs() < 1e-12 && (p.x.hi - 500.0).abs() < 1e-9);
        assert_eq!(p.y_label, format!("PSD of y_{{{}}} (mm²/Hz)", i + 1));
        assert_eq!(p.curves.len(), 2);
        let c = &p.curves[1];
        assert_eq!(c.color, controller_style(ControllerKind::LqrNnParamError).0);
        assert_eq!(c.points.len(), 1024);
        let (f_peak, v_peak) = c
            .points
            .iter()
            .copied()
            .fold((0.0, 0.0), |a, q| if q.1 > a.1 { q } else { a });
        // y = 0.1 z1 - 0.1 mm sin(2π f t): the largest bin is that of the 0.2 mm at 2 Hz
        let f = [37.0, 60.0][i];
        assert!((f_peak - 2.0).abs() <= df / 2.0, "peak at {f_peak} Hz");
        // the tone's power (0.1 mm)²/2 over its three Hann bins
        let k = (f / df).round() as usize;
        let band: f64 = c.points[k - 3..k + 2].iter().map(|q| q.1).sum::<f64>() * df;
        assert!((band / (0.1f64.powi(2) / 2.0) - 1.0).abs() < 0.05, "{band}");
        assert!(v_peak <= p.y.hi && p.y.lo >= p.y.hi * 1e-12 * 0.999);
    }
    let svg = fig.render_svg().unwrap();
    let t = texts(&svg);
    for want in [
        "(a) PSD of y₁",
        "PSD of y₂ (mm²/Hz)",
        "frequency f (Hz)",
        "LQR alone",
    ] {
        assert!(t.iter().any(|s| s == want), "missing '{want}' in {t:?}");
    }
    assert!(svg.contains(&hex(controller_style(ControllerKind::Lqr).0)));
    // pi-lead has no spectrum: a note, and it is absent from the figure
    let note = spectrum_note(&runs).unwrap();
    assert!(note.contains("pi-lead"), "{note}");
    assert!(spectrum_note(&runs[..2]).is_none());
    assert!(error_spectrum_figure(&runs[2..]).is_none());
    assert!(
        spectrum_note(&runs[2..])
            .unwrap()
            .starts_with("No error-spectrum plot")
    );
}

#[test]
fn views_figures_of_a_run() {
    let runs = [
        synthetic(ControllerKind::Lqr, 3000, true),
        synthetic(ControllerKind::LqrNnEmod, 3000, true),
    ];
    let figs = view_figures(&runs, ExcitationQuantity::Displacement);
    let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
    assert_eq!(
        stems,
        [
            "sync-lqr",
            "sync-lqr-nn-emod",
            "excitation",
            "error-spectrum"
        ]
    );
    for f in &figs {
        assert!(!f.caption.is_empty());
        let png = f.figure.render_png().unwrap();
        assert!(png.len() > 1000, "{}", f.stem);
    }
    // a run too short for one segment: no spectrum, no figure
    let short = [synthetic(ControllerKind::Lqr, 12, true)];
    assert!(short[0].spectrum.is_none());
    let stems: Vec<String> = view_figures(&short, ExcitationQuantity::Displacement)
        .into_iter()
        .map(|f| f.stem)
        .collect();
    assert_eq!(stems, ["sync-lqr", "excitation"]);
}

#[test]
fn views_sweep_cdf_in_the_run_style() {
    use dss_nn::plot::ise_cdf_figure;
    use dss_nn::sweep::{SampleStatus, SweepRow, SweepTable};
    // 1 output: metrics [ise_y1, ise_total, ...]; lqr ISE totals 1e-6..4e-6, emod 2e-7,
    // 5e-7, 8e-7 and one diverged sample
    let row = |sample: usize, controller: &str, ise: Option<f64>| SweepRow {
        sample,
        controller: controller.into(),
        values: vec![],
        status: if ise.is_some() {
            SampleStatus::Ok
        } else {
            SampleStatus::Diverged
        },
        metrics: vec![ise, ise],
        detail: String::new(),
    };
    let lqr = [1e-6, 4e-6, 2e-6, 3e-6];
    let emod = [Some(5e-7), Some(2e-7), None, Some(8e-7)];
    let mut rows = Vec::new();
    for k in 0..4 {
        rows.push(row(k, "lqr", Some(lqr[k])));
        rows.push(row(k, "lqr-nn-emod", emod[k]));
    }
    let table = SweepTable {
        columns: vec![],
        n_outputs: 1,
        criteria: false,
        controllers: vec!["lqr".into(), "lqr-nn-emod".into()],
        rows,
    };
    let fig = ise_cdf_figure(&table);
    assert_eq!(
        fig.title,
        "ISE total over 4 samples: empirical CDF per controller"
    );
    let p = &fig.panels[0];
    // the x range: smallest and largest ISE total widened by 1.5, log scale
    assert!(p.x.log && (p.x.lo - 2e-7 / 1.5).abs() < 1e-20 && (p.x.hi - 6e-6).abs() < 1e-18);
    assert_eq!(p.curves.len(), 2);
    let (a, b) = (&p.curves[0], &p.curves[1]);
    assert_eq!(a.color, controller_style(ControllerKind::Lqr).0);
    assert_eq!(
        (b.color, b.dashed),
        controller_style(ControllerKind::LqrNnEmod)
    );
    assert_eq!(a.label.as_deref(), Some("LQR alone (lqr)"));
    assert_eq!(
        b.label.as_deref(),
        Some("LQR + NN, law (18) (Theorem 1) (lqr-nn-emod): 1 of 4 not ok")
    );
    // staircase: (lo, 0), then two points per ok sample, then (hi, m / N)
    assert_eq!(a.points.len(), 2 + 2 * 4);
    assert_eq!(a.points[1], (1e-6, 0.0));
    assert_eq!(a.points[2], (1e-6, 0.25));
    assert_eq!(*a.points.last().unwrap(), (p.x.hi, 1.0));
    assert_eq!(*b.points.last().unwrap(), (p.x.hi, 0.75));
    let svg = fig.render_svg().unwrap();
    let t = texts(&svg);
    for want in [
        "ISE total ∫ Σ yᵢ² dt (m² s), log scale",
        "fraction of samples",
        "LQR alone (lqr)",
    ] {
        assert!(t.iter().any(|s| s == want), "missing '{want}' in {t:?}");
    }
    assert!(svg.contains(&hex(controller_style(ControllerKind::LqrNnEmod).0)));
}
