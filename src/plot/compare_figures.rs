//! The overlays of `dss-nn compare` ([`super::compare`]): per controller, the DSS error
//! `y_i(t)` and the running ISE of every run in one panel, each run in its own colour, dash
//! and width ([`run_style`]), named in the figure's legend by its label.
//!
//! The running ISE is drawn on a log axis when the runs' final values span more than a
//! decade ([`super::figures::ise_log_axis`]), else on a linear one from zero.

use super::chart::{Axis, Curve, Figure, LegendEntry, LegendPosition, Panel};
use super::compare::{RunDir, Series};
use super::figures::NamedFigure;

/// matplotlib's tab10 colours: the runs of `compare`, an adaptive row's weights.
pub(super) const TAB10: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// The colour, dash and width of run `i`: a 10-colour palette; the first run solid and 4 px
/// wide, the later ones 2 px, every second of them dashed, so that a run drawn over the
/// first never hides it (the first stays visible on both sides of the thinner line).
pub(super) fn run_style(i: usize) -> ((u8, u8, u8), bool, u32) {
    (
        TAB10[i % TAB10.len()],
        i % 2 == 1,
        if i == 0 { 4 } else { 2 },
    )
}

fn legend(runs: &[RunDir]) -> Vec<LegendEntry> {
    runs.iter()
        .enumerate()
        .map(|(i, r)| {
            let (color, dashed, width) = run_style(i);
            LegendEntry {
                label: r.label.clone(),
                color,
                dashed,
                width,
            }
        })
        .collect()
}

/// One panel per controller with one curve per run, `value(series)` in the given unit.
fn overlay(
    runs: &[RunDir],
    title: String,
    y_label: &str,
    symmetric: bool,
    value: impl Fn(&Series) -> Option<Vec<f64>>,
) -> Figure {
    let mut controllers: Vec<&str> = Vec::new();
    for r in runs {
        for s in &r.series {
            if !controllers.contains(&s.controller.as_str()) {
                controllers.push(&s.controller);
            }
        }
    }
    let end = runs
        .iter()
        .flat_map(|r| r.series.iter().filter_map(|s| s.t.last().copied()))
        .fold(0.0, f64::max);
    let x = Axis::linear(0.0, if end > 0.0 { end } else { 1.0 });
    let mut panels: Vec<Panel> = controllers
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let curves: Vec<Curve> = runs
                .iter()
                .enumerate()
                .filter_map(|(i, r)| {
                    let s = r.series.iter().find(|s| s.controller == *c)?;
                    let v = value(s)?;
                    let (color, dashed, width) = run_style(i);
                    Some(Curve {
                        label: None,
                        points: s.t.iter().copied().zip(v).collect(),
                        color,
                        dashed,
                        width,
                    })
                })
                .collect();
            let ys = curves.iter().flat_map(|c| c.points.iter().map(|p| &p.1));
            let finals: Vec<f64> = curves
                .iter()
                .filter_map(|c| c.points.last().map(|p| p.1))
                .collect();
            let y = if symmetric {
                Axis::symmetric(ys.fold(0.0_f64, |m, v| m.max(v.abs())))
            } else {
                super::figures::ise_log_axis(&finals).unwrap_or_else(|| Axis::covering(ys, true))
            };
            Panel {
                title: format!("({}) {c}", (b'a' + (k % 26) as u8) as char),
                x_label: "time t (s)".into(),
                y_label: y_label.into(),
                x,
                y,
                curves,
                legend: LegendPosition::UpperLeft,
            }
        })
        .collect();
    if panels.is_empty() {
        panels.push(Panel {
            title: "(no time series)".into(),
            x_label: "time t (s)".into(),
            y_label: y_label.into(),
            x,
            y: Axis::linear(0.0, 1.0),
            curves: Vec::new(),
            legend: LegendPosition::UpperLeft,
        });
    }
    let rows = panels.len();
    Figure {
        title,
        rows,
        cols: 1,
        panels,
        size: (1200, 150 + 260 * rows as u32),
        legend: legend(runs),
    }
}

/// The overlay figures: `compare-dss-error-y<i>` per channel and `compare-ise`.
pub fn compare_figures(runs: &[RunDir]) -> Vec<NamedFigure> {
    let ny = runs
        .iter()
        .flat_map(|r| r.series.iter().map(|s| s.y.len()))
        .max()
        .unwrap_or(0);
    let names = runs
        .iter()
        .map(|r| r.label.as_str())
        .collect::<Vec<_>>()
        .join(" vs ");
    let mut out = Vec::new();
    for i in 0..ny {
        out.push(NamedFigure {
            stem: format!("compare-dss-error-y{}", i + 1),
            caption: format!(
                "DSS error y{} of each controller, one curve per run ({names}).",
                i + 1
            ),
            figure: overlay(
                runs,
                format!("DSS error y_{{{}}} per controller: {names}", i + 1),
                &format!("y_{{{}}} (mm)", i + 1),
                true,
                |s| s.y.get(i).map(|v| v.iter().map(|x| x * 1e3).collect()),
            ),
        });
    }
    out.push(NamedFigure {
        stem: "compare-ise".into(),
        caption: format!(
            "Total running ISE (sum over the channels) of each controller, one curve per run \
             ({names})."
        ),
        figure: overlay(
            runs,
            format!("Running ISE per controller: {names}"),
            "Σ ISE (mm² s)",
            false,
            |s| {
                if s.ise.is_empty() {
                    return None;
                }
                let mut tot = vec![0.0; s.t.len()];
                for c in &s.ise {
                    for (t, v) in tot.iter_mut().zip(c) {
                        *t += v * 1e6;
                    }
                }
                Some(tot)
            },
        ),
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(label: &str, scale: f64) -> RunDir {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.01).collect();
        let y: Vec<f64> = t.iter().map(|t| scale * 1e-3 * t.sin()).collect();
        let ise: Vec<f64> = t.iter().map(|t| scale * scale * 1e-6 * t).collect();
        RunDir {
            label: label.into(),
            dir: label.into(),
            metrics: Vec::new(),
            summary: Vec::new(),
            series: vec![Series {
                controller: "lqr".into(),
                t,
                y: vec![y],
                ise: vec![ise],
            }],
        }
    }

    #[test]
    fn overlays_name_the_runs_and_keep_the_first_visible_under_the_second() {
        let runs = [run("rig A", 1.0), run("rig B", 1.0), run("rig C", 10.0)];
        let figs = compare_figures(&runs);
        let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
        assert_eq!(stems, ["compare-dss-error-y1", "compare-ise"]);
        for f in &figs {
            let labels: Vec<&str> = f.figure.legend.iter().map(|e| e.label.as_str()).collect();
            assert_eq!(labels, ["rig A", "rig B", "rig C"], "{}", f.stem);
            let curves = &f.figure.panels[0].curves;
            assert_eq!(curves.len(), 3);
            // the first run solid and wider than the second, which is dashed, on top of it
            assert!(!curves[0].dashed && curves[1].dashed);
            assert!(curves[0].width > curves[1].width);
            assert_ne!(curves[0].color, curves[1].color);
            for (c, e) in curves.iter().zip(&f.figure.legend) {
                assert_eq!((c.color, c.dashed, c.width), (e.color, e.dashed, e.width));
            }
        }
        // the ISEs end at 0.99, 0.99 and 99 mm² s: more than a decade, a log axis
        assert!(figs[1].figure.panels[0].y.log);
        let close = compare_figures(&[run("a", 1.0), run("b", 2.0)]);
        assert!(!close[1].figure.panels[0].y.log);
        // the labels are in the SVG's text
        let svg = figs[0].figure.render_svg().unwrap();
        for l in ["rig A", "rig B", "rig C", "DSS error y₁ per controller"] {
            assert!(svg.contains(l), "{l}");
        }
    }
}
