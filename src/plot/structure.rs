//! Figures of a component plant with a reference structure (the vRTHS benchmark's views):
//!
//! | stem | content |
//! |---|---|
//! | `tracking` | the measured specimen displacement `x_m` (= `z2`) against the numerical substructure's interface output `y_n1` (= `z1`), one panel per controller |
//! | `floor-<i>` | floor `i` of the numerical substructure (`y_ni`) against the reference structure's response `x_ri`, one panel per controller |
//!
//! Displacements in mm, time in s. The reference curve is the same on every panel (it does
//! not depend on the controller): grey dashed.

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

fn figure(title: String, panels: Vec<Panel>, legend: Vec<LegendEntry>) -> Figure {
    let rows = panels.len().max(1);
    Figure {
        title,
        rows,
        cols: 1,
        panels,
        size: (1200, 140 + 260 * rows as u32),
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
                });
                curves.push(Curve {
                    label: None,
                    points: mm(&r.trace.t, z2),
                    color,
                    dashed: false,
                });
            }
            run_panel(i, r, "x_m, y_n1 (mm)".into(), (x, y), curves)
        })
        .collect();
    figure(
        "Tracking: measured specimen displacement x_m (solid) against the target y_n1 (grey dashed)".into(),
        panels,
        vec![
            LegendEntry {
                label: "target y_n1 (numerical substructure, floor 1)".into(),
                color: REFERENCE_COLOR,
                dashed: true,
            },
            LegendEntry {
                label: "measured x_m (controller's colour)".into(),
                color: (31, 119, 180),
                dashed: false,
            },
        ],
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
                });
            }
            if let Some(yn) = yn {
                curves.push(Curve {
                    label: None,
                    points: mm(&r.trace.t, yn),
                    color,
                    dashed: false,
                });
            }
            run_panel(i, r, format!("floor {} (mm)", floor + 1), (x, y), curves)
        })
        .collect();
    figure(
        format!(
            "Floor {}: numerical substructure y_n{} (solid) against the reference structure x_r{} (grey dashed)",
            floor + 1,
            floor + 1,
            floor + 1
        ),
        panels,
        vec![
            LegendEntry {
                label: "reference structure x_r (unpartitioned)".into(),
                color: REFERENCE_COLOR,
                dashed: true,
            },
            LegendEntry {
                label: "numerical substructure y_n (controller's colour)".into(),
                color: (31, 119, 180),
                dashed: false,
            },
        ],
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
