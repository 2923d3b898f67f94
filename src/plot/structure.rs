//! Figures of a component plant with a reference structure (the vRTHS benchmark's views):
//!
//! | stem | content |
//! |---|---|
//! | `tracking` | the measured specimen displacement `x_m` (= `z2`) against the numerical substructure's interface output `y_n1` (= `z1`), one panel per controller |
//! | `floor-<i>` | floor `i` of the numerical substructure (`y_ni`) against the reference structure's response `x_ri`, one panel per controller |
//!
//! Displacements in mm, time in s. The reference curve is the same on every panel (it does
//! not depend on the controller): grey dashed.
//!
//! Each controller has a row of two panels: the whole record, then a zoom on the strong
//! motion ([`strong_motion_window`]: from the first to the last sample where the ground
//! acceleration `|a_g|` (the excitation `d`, every channel) reaches
//! [`STRONG_MOTION_FRACTION`] = 20 % of its peak), on a y axis of its own (the largest value
//! inside the window, shared by the zoom panels). Without such a window (no excitation, a
//! zero record) the row has the whole record only.

use super::chart::{Axis, Curve, Figure, LegendEntry, LegendPosition, Panel};
use super::figures::{NamedFigure, controller_style, controller_title, max_abs, time_axis};
use crate::sim::RunResult;

const REFERENCE_COLOR: (u8, u8, u8) = (60, 60, 60);

fn mm(t: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    t.iter().zip(v).map(|(&t, &v)| (t, 1e3 * v)).collect()
}

/// Panel `i` of a per-controller figure: lettered title, time axis, the given curves.
fn run_panel(
    i: usize,
    r: &RunResult,
    y_label: String,
    (x, y): (Axis, Axis),
    curves: Vec<Curve>,
) -> Panel {
    Panel {
        title: format!(
            "({}) {}",
            (b'a' + (i % 26) as u8) as char,
            controller_title(r.controller)
        ),
        x_label: "time t (s)".into(),
        y_label,
        x,
        y,
        curves,
        legend: LegendPosition::UpperRight,
    }
}

/// The fraction of the peak `|a_g|` that delimits the strong-motion window.
pub const STRONG_MOTION_FRACTION: f64 = 0.2;

/// The strong-motion window `[t_a, t_b]` of the record `a` sampled at `t`: the first and the
/// last time where `|a|` reaches `fraction` of its peak (`|a_k| >= fraction · max |a|`). A
/// window of one sample is widened to 1 % of the record each way. `None` for an empty or
/// all-zero (or non-finite) record, or a `fraction` outside `(0, 1]`.
pub fn strong_motion_window(t: &[f64], a: &[f64], fraction: f64) -> Option<(f64, f64)> {
    let n = t.len().min(a.len());
    if n == 0 || !(fraction > 0.0 && fraction <= 1.0) {
        return None;
    }
    let peak = a[..n]
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    if peak == 0.0 {
        return None;
    }
    let strong = |k: &usize| a[*k].abs() >= fraction * peak;
    let first = (0..n).find(strong)?;
    let last = (0..n).rev().find(strong)?;
    let (ta, tb) = (t[first], t[last]);
    if tb > ta {
        return Some((ta, tb));
    }
    let span = t[n - 1] - t[0];
    let pad = if span > 0.0 { 0.01 * span } else { 0.5 };
    let (lo, hi) = ((ta - pad).max(t[0]), (tb + pad).min(t[n - 1]));
    Some(if hi > lo {
        (lo, hi)
    } else {
        (ta - pad, tb + pad)
    })
}

/// The strong-motion window of the runs' excitation (the longest run's `d`, every channel).
fn window_of(results: &[RunResult]) -> Option<(f64, f64)> {
    let r = results.iter().max_by_key(|r| r.trace.len())?;
    let n = r.trace.len();
    let peak_abs: Vec<f64> = (0..n)
        .map(|k| r.trace.d.iter().fold(0.0_f64, |m, d| m.max(d[k].abs())))
        .collect();
    strong_motion_window(&r.trace.t, &peak_abs, STRONG_MOTION_FRACTION)
}

/// The points of `curve` inside `[a, b]`.
fn clipped(curve: &Curve, (a, b): (f64, f64)) -> Curve {
    Curve {
        points: curve
            .points
            .iter()
            .copied()
            .filter(|p| p.0 >= a && p.0 <= b)
            .collect(),
        ..curve.clone()
    }
}

/// A row per run: the whole record (`full`), then its zoom on the strong-motion window.
fn with_zoom(results: &[RunResult], full: Vec<Panel>, window: Option<(f64, f64)>) -> Vec<Panel> {
    let Some(w) = window else {
        return full;
    };
    let zoomed: Vec<Vec<Curve>> = full
        .iter()
        .map(|p| p.curves.iter().map(|c| clipped(c, w)).collect())
        .collect();
    let y = Axis::symmetric(
        zoomed
            .iter()
            .flatten()
            .flat_map(|c| c.points.iter().map(|p| p.1.abs()))
            .fold(0.0, f64::max),
    );
    let mut out = Vec::with_capacity(2 * full.len());
    for (i, (p, curves)) in full.into_iter().zip(zoomed).enumerate() {
        let r = &results[i];
        let zoom = Panel {
            title: format!(
                "({}) {}: strong motion {:.2} - {:.2} s (|a_{{g}}| ≥ {:.0} % of its peak)",
                (b'a' + ((2 * i + 1) % 26) as u8) as char,
                controller_title(r.controller),
                w.0,
                w.1,
                100.0 * STRONG_MOTION_FRACTION
            ),
            x: Axis::linear(w.0, w.1),
            y,
            curves,
            ..p.clone()
        };
        let mut p = p;
        p.title = format!(
            "({}) {}: whole record",
            (b'a' + ((2 * i) % 26) as u8) as char,
            controller_title(r.controller)
        );
        out.push(p);
        out.push(zoom);
    }
    out
}

fn figure(
    title: String,
    panels: Vec<Panel>,
    legend: Vec<LegendEntry>,
    window: Option<(f64, f64)>,
) -> Figure {
    let cols = if window.is_some() { 2 } else { 1 };
    let rows = panels.len().div_ceil(cols).max(1);
    Figure {
        title,
        rows,
        cols,
        panels,
        size: (
            1200 * cols as u32 - 300 * (cols as u32 - 1),
            140 + 260 * rows as u32,
        ),
        legend,
    }
}

/// `x_m` (the controller's colour) against `y_n1` (dark grey, dashed), one panel per
/// controller.
pub fn tracking_figure(results: &[RunResult]) -> Figure {
    let y = Axis::symmetric(
        1e3 * max_abs(
            results
                .iter()
                .flat_map(|r| r.trace.z1.iter().chain(r.trace.z2.iter())),
        ),
    );
    let x = time_axis(results);
    let panels = results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (color, _) = controller_style(r.controller);
            let mut curves = Vec::new();
            if let (Some(z1), Some(z2)) = (r.trace.z1.first(), r.trace.z2.first()) {
                curves.push(Curve {
                    label: None,
                    points: mm(&r.trace.t, z1),
                    color: REFERENCE_COLOR,
                    dashed: true,
                    width: 2,
                });
                curves.push(Curve {
                    label: None,
                    points: mm(&r.trace.t, z2),
                    color,
                    dashed: false,
                    width: 2,
                });
            }
            run_panel(i, r, "x_{m}, y_{n1} (mm)".into(), (x, y), curves)
        })
        .collect();
    let window = window_of(results);
    let panels = with_zoom(results, panels, window);
    figure(
        "Tracking: measured specimen displacement x_{m} (solid) against the target y_{n1} (grey dashed)".into(),
        panels,
        vec![
            LegendEntry {
                label: "target y_{n1} (numerical substructure, floor 1)".into(),
                color: REFERENCE_COLOR,
                dashed: true,
                width: 2,
            },
            LegendEntry {
                label: "measured x_{m} (controller's colour)".into(),
                color: (31, 119, 180),
                dashed: false,
                width: 2,
            },
        ],
        window,
    )
}

/// Floor `floor` (0-based) of the numerical substructure against the reference structure.
pub fn floor_figure(results: &[RunResult], floor: usize) -> Figure {
    fn series(r: &RunResult, floor: usize) -> (Option<&Vec<f64>>, Option<&Vec<f64>>) {
        let yn = if floor < r.trace.z1.len() {
            r.trace.z1.get(floor)
        } else {
            r.trace.others.get(floor - r.trace.z1.len())
        };
        (yn, r.trace.reference.get(floor))
    }
    let y = Axis::symmetric(
        1e3 * max_abs(results.iter().flat_map(|r| {
            let (a, b) = series(r, floor);
            a.into_iter().chain(b)
        })),
    );
    let x = time_axis(results);
    let panels = results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (color, _) = controller_style(r.controller);
            let (yn, xr) = series(r, floor);
            let mut curves = Vec::new();
            if let Some(xr) = xr {
                curves.push(Curve {
                    label: None,
                    points: mm(&r.trace.t, xr),
                    color: REFERENCE_COLOR,
                    dashed: true,
                    width: 2,
                });
            }
            if let Some(yn) = yn {
                curves.push(Curve {
                    label: None,
                    points: mm(&r.trace.t, yn),
                    color,
                    dashed: false,
                    width: 2,
                });
            }
            run_panel(i, r, format!("floor {} (mm)", floor + 1), (x, y), curves)
        })
        .collect();
    let window = window_of(results);
    let panels = with_zoom(results, panels, window);
    figure(
        format!(
            "Floor {}: numerical substructure y_{{n{}}} (solid) against the reference structure x_{{r{}}} (grey dashed)",
            floor + 1,
            floor + 1,
            floor + 1
        ),
        panels,
        vec![
            LegendEntry {
                label: "reference structure x_{r} (unpartitioned)".into(),
                color: REFERENCE_COLOR,
                dashed: true,
                width: 2,
            },
            LegendEntry {
                label: "numerical substructure y_{n} (controller's colour)".into(),
                color: (31, 119, 180),
                dashed: false,
                width: 2,
            },
        ],
        window,
    )
}

/// The figures of this module for `results` (none without a reference structure).
pub fn structure_figures(results: &[RunResult]) -> Vec<NamedFigure> {
    let n_floors = results
        .iter()
        .map(|r| r.trace.reference.len())
        .max()
        .unwrap_or(0);
    if n_floors == 0 {
        return Vec::new();
    }
    let mut out = vec![NamedFigure {
        stem: "tracking".into(),
        caption: "Tracking of the interface: the measured specimen displacement x_m against the numerical substructure's floor 1 y_n1.".into(),
        figure: tracking_figure(results),
    }];
    for f in 0..n_floors {
        out.push(NamedFigure {
            stem: format!("floor-{}", f + 1),
            caption: format!(
                "Floor {} of the numerical substructure against the reference structure's response.",
                f + 1
            ),
            figure: floor_figure(results, f),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strong_motion_window_spans_the_samples_above_the_fraction_of_the_peak() {
        // a synthetic record at 100 Hz over 10 s: quiet, a burst of peak 2 between 3 s and
        // 5 s, a tail that stays below 20 % of the peak (0.3 < 0.4)
        let t: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
        let a: Vec<f64> = t
            .iter()
            .map(|&t| {
                if (3.0..=5.0).contains(&t) {
                    2.0 * (std::f64::consts::PI * (t - 3.0) / 2.0).sin() * (20.0 * t).cos()
                } else if t > 5.0 {
                    0.3 * (7.0 * t).sin()
                } else {
                    0.01
                }
            })
            .collect();
        let peak = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let (ta, tb) = strong_motion_window(&t, &a, STRONG_MOTION_FRACTION).unwrap();
        // the first and the last sample reaching 0.2 peak, found independently
        let first = t
            .iter()
            .zip(&a)
            .find(|(_, v)| v.abs() >= 0.2 * peak)
            .unwrap();
        let last = t
            .iter()
            .zip(&a)
            .rev()
            .find(|(_, v)| v.abs() >= 0.2 * peak)
            .unwrap();
        assert_eq!((ta, tb), (*first.0, *last.0));
        assert!(ta > 3.0 && ta < 3.5 && tb > 4.5 && tb < 5.0, "[{ta}, {tb}]");
        // a negative peak counts as much as a positive one
        let neg: Vec<f64> = a.iter().map(|v| -v).collect();
        assert_eq!(strong_motion_window(&t, &neg, 0.2), Some((ta, tb)));
        // the whole record at fraction 0 is refused; at 1 only the peak: widened by 1 %
        assert_eq!(strong_motion_window(&t, &a, 0.0), None);
        let (pa, pb) = strong_motion_window(&t, &a, 1.0).unwrap();
        assert!((pb - pa - 0.2).abs() < 1e-9, "[{pa}, {pb}]");
        // nothing to zoom on: no samples, a zero record
        assert_eq!(strong_motion_window(&[], &[], 0.2), None);
        assert_eq!(strong_motion_window(&t, &vec![0.0; t.len()], 0.2), None);
    }
}
