//! Rendering of [`dss_nn::plot::Figure`] in memory: PNG size and content, peaks kept by the
//! per-column decimation, SVG text, and typed errors for inconsistent figures.

use dss_nn::plot::{Axis, Curve, Figure, LegendPosition, PlotError, register_fonts};
use dss_nn::plot::{bode_figure, sliding_rms, unwrap_degrees};
use nalgebra::{Complex, DMatrix};

const RED: (u8, u8, u8) = (214, 39, 40);

fn panel(curves: Vec<Curve>, x: Axis, y: Axis) -> dss_nn::plot::Panel {
    dss_nn::plot::Panel {
        title: "spike test".into(),
        x_label: "time t (s)".into(),
        y_label: "y (mm)".into(),
        x,
        y,
        curves,
        legend: LegendPosition::UpperRight,
    }
}

fn figure(panels: Vec<dss_nn::plot::Panel>) -> Figure {
    Figure {
        title: "Render test".into(),
        rows: 1,
        cols: 1,
        panels,
        size: (800, 400),
        legend: Vec::new(),
    }
}

fn decode(png: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut r = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Rows (top = 0) where a pixel of `color` appears.
fn rows_with(color: (u8, u8, u8), w: u32, rgb: &[u8]) -> Vec<usize> {
    let mut rows: Vec<usize> = rgb
        .chunks(3)
        .enumerate()
        .filter(|(_, p)| (p[0], p[1], p[2]) == color)
        .map(|(i, _)| i / w as usize)
        .collect();
    rows.dedup();
    rows
}

#[test]
fn plots_font_registers() {
    register_fonts().unwrap();
    register_fonts().unwrap(); // idempotent
}

#[test]
fn plots_single_sample_spike_survives_decimation() {
    // 200 000 samples of zero with one sample at 1.0: 250 samples per pixel column.
    let n = 200_000;
    let pts: Vec<(f64, f64)> = (0..n)
        .map(|k| (k as f64 / n as f64, if k == 123_457 { 1.0 } else { 0.0 }))
        .collect();
    let curve = Curve {
        label: None,
        points: pts,
        color: RED,
        dashed: false,
        width: 2,
    };
    let flat = |c: &Curve| Curve {
        points: c.points.iter().map(|&(x, _)| (x, 0.0)).collect(),
        ..c.clone()
    };
    let x = Axis::linear(0.0, 1.0);
    let y = Axis::linear(-1.1, 1.1);
    let (w, h, spike) = decode(
        &figure(vec![panel(vec![curve.clone()], x, y)])
            .render_png()
            .unwrap(),
    );
    assert_eq!((w, h), (800, 400));
    let (_, _, zero) = decode(
        &figure(vec![panel(vec![flat(&curve)], x, y)])
            .render_png()
            .unwrap(),
    );
    let rs = rows_with(RED, w, &spike);
    let rz = rows_with(RED, w, &zero);
    assert!(!rz.is_empty(), "the zero line is drawn");
    // the zero line is a few pixels thick; the spike reaches far above it (y = 1 is ~45 %
    // of the plot height above y = 0)
    let top_spike = *rs.iter().min().unwrap();
    let top_zero = *rz.iter().min().unwrap();
    assert!(
        top_zero - top_spike > 100,
        "spike top row {top_spike}, zero line top row {top_zero}"
    );
}

#[test]
fn plots_out_of_range_values_stay_inside_the_panel() {
    let curve = Curve {
        label: Some("big".into()),
        points: vec![(0.0, -1e9), (0.5, 1e9), (1.0, f64::NAN)],
        color: RED,
        dashed: false,
        width: 2,
    };
    let fig = figure(vec![panel(
        vec![curve],
        Axis::linear(0.0, 1.0),
        Axis::linear(-1.0, 1.0),
    )]);
    let (w, h, rgb) = decode(&fig.render_png().unwrap());
    let rows = rows_with(RED, w, &rgb);
    // the caption (~35 px) and the x label area (~44 px) have no curve pixels
    assert!(*rows.first().unwrap() > 30, "{rows:?}");
    assert!(*rows.last().unwrap() < h as usize - 40, "{rows:?}");
}

#[test]
fn plots_svg_has_titles_labels_and_legend_text() {
    let curve = Curve {
        label: Some("controller A".into()),
        points: (0..50).map(|k| (k as f64, (k as f64).sin())).collect(),
        color: RED,
        dashed: true,
        width: 2,
    };
    let fig = figure(vec![panel(
        vec![curve],
        Axis::linear(0.0, 49.0),
        Axis::symmetric(1.0),
    )]);
    let svg = fig.render_svg().unwrap();
    assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"));
    // the contents of the <text> elements
    let texts: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .map(|s| {
            let body = &s[s.find('>').unwrap() + 1..];
            body[..body.find("</text>").unwrap()].trim()
        })
        .collect();
    for t in [
        "Render test",
        "spike test",
        "time t (s)",
        "y (mm)",
        "controller A",
        "0.0",
    ] {
        assert!(texts.contains(&t), "missing <text>{t}</text> in {texts:?}");
    }
}

#[test]
fn plots_inconsistent_figures_are_typed_errors() {
    let x = Axis::linear(0.0, 1.0);
    let bad_axes = [
        Axis::linear(1.0, 1.0),
        Axis::log(0.0, 10.0),
        Axis::linear(f64::NAN, 1.0),
    ];
    for y in bad_axes {
        let e = figure(vec![panel(vec![], x, y)]).render_png().unwrap_err();
        assert!(
            matches!(&e, PlotError::Draw { message, .. } if message.contains("invalid y axis")),
            "{e}"
        );
    }
    let mut f = figure(vec![panel(vec![], x, x), panel(vec![], x, x)]);
    let e = f.render_svg().unwrap_err();
    assert!(
        matches!(&e, PlotError::Figure { problem, .. } if problem.contains("2 panels")),
        "{e}"
    );
    f.rows = 2;
    f.size = (100, 100);
    let e = f.render_png().unwrap_err();
    assert!(
        matches!(&e, PlotError::Figure { problem, .. } if problem.contains("size")),
        "{e}"
    );

    let one = vec![DMatrix::from_element(2, 2, Complex::new(1.0, 0.0)); 3];
    let e = bode_figure(&[1.0, 2.0], &one, &one).unwrap_err();
    assert!(e.to_string().contains("2 frequencies but 3 K_y"), "{e}");
    let other = vec![DMatrix::from_element(2, 1, Complex::new(1.0, 0.0)); 3];
    let e = bode_figure(&[1.0, 2.0, 3.0], &one, &other).unwrap_err();
    assert!(e.to_string().contains("differ in shape"), "{e}");
    let e = bode_figure(&[0.0, 2.0, 3.0], &one, &one).unwrap_err();
    assert!(e.to_string().contains("positive"), "{e}");
}

#[test]
fn plots_bode_of_an_integrator_and_a_lag() {
    // K_y = 1/(j w) (gain 1/w, phase -90), K_d = 1/(1 + j w / 10): 2 x 2 copies
    let f: Vec<f64> = (0..50).map(|k| 0.1 * 1.2f64.powi(k)).collect();
    let w: Vec<f64> = f.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let ky: Vec<_> = w
        .iter()
        .map(|w| DMatrix::from_element(2, 2, Complex::new(0.0, -1.0 / w)))
        .collect();
    let kd: Vec<_> = w
        .iter()
        .map(|w| DMatrix::from_element(2, 2, Complex::new(1.0, 0.0) / Complex::new(1.0, w / 10.0)))
        .collect();
    let fig = bode_figure(&f, &ky, &kd).unwrap();
    assert_eq!((fig.rows, fig.cols, fig.panels.len()), (4, 2, 8));
    let gain = &fig.panels[0];
    // gain in dB on a linear axis over a log frequency axis
    assert!(!gain.y.log && gain.x.log);
    assert!(gain.y_label.ends_with("(dB)"), "{}", gain.y_label);
    for (k, &(fk, g)) in gain.curves[0].points.iter().enumerate() {
        let db = -20.0 * w[k].log10();
        assert!(
            (fk - f[k]).abs() == 0.0 && (g - db).abs() < 1e-12,
            "{g} vs {db}"
        );
        assert!(gain.y.lo <= g && g <= gain.y.hi);
    }
    // the axis covers both curves: K_y from +4.0 dB (0.1 Hz) to -73.5 dB, K_d 0 dB down
    let phase = &fig.panels[2]; // row 1, col 0: phase of entry (1, 1)
    assert!(phase.title.starts_with("phase of K_{y,11}"));
    for &(_, p) in &phase.curves[0].points {
        assert!((p + 90.0).abs() < 1e-9, "{p}");
    }
    assert!(phase.curves[1].dashed && !phase.curves[0].dashed);
    let png = fig.render_png().unwrap();
    assert_eq!(decode(&png).0, fig.size.0);
}

#[test]
fn plots_sliding_rms_and_unwrap() {
    let x: Vec<f64> = (0..400)
        .map(|k| if k % 2 == 0 { 3.0 } else { -3.0 })
        .collect();
    let r = sliding_rms(&x, 10, 7);
    assert_eq!(r.len(), (400 - 10) / 7 + 1);
    assert!(r.iter().all(|&(_, v)| (v - 3.0).abs() < 1e-12));
    assert!(sliding_rms(&x, 0, 1).is_empty() && sliding_rms(&x, 10, 0).is_empty());
    let mut p: Vec<f64> = (0..20)
        .map(|k| {
            let a = -30.0 * k as f64; // falls through -180 repeatedly
            (a + 180.0).rem_euclid(360.0) - 180.0
        })
        .collect();
    unwrap_degrees(&mut p);
    for (k, v) in p.iter().enumerate() {
        assert!((v + 30.0 * k as f64).abs() < 1e-9, "{k}: {v}");
    }
}
