//! The views of a DSS test an engineer asks for first, for any excitation:
//!
//! | stem | content |
//! |---|---|
//! | `sync-<controller>` | per channel `i` (a row each): `z1_i` (grey dashed) and `z2_i` (the controller's colour) over time, and `z2_i` against `z1_i` with the 45° line of perfect synchronization |
//! | `excitation` | the excitation `d_i(t)`, one panel per channel (the same for every controller) |
//! | `error-spectrum` | the Welch PSD of `y_i` ([`crate::sim::spectrum`], accumulated during the run), one panel per channel, one curve per controller, log-log up to Nyquist |
//!
//! Units: displacements `z1`, `z2` in mm; `d` in mm (m/s² for a ground-motion record, whose
//! `d` is the ground acceleration); PSD in mm²/Hz (the run holds m²/Hz: times 1e6), frequency
//! in Hz, time in s. Colours and dashes are those of every run figure
//! ([`controller_style`]); the target `z1` is dark grey dashed as the references of
//! [`super::structure`].
//!
//! One synchronization figure per controller (as `compensation-<controller>`), not one
//! figure with a panel per controller: each controller needs `2 ny` panels (time and
//! `z2`-against-`z1` per channel), which would make 16 panels for four controllers on two
//! channels. The `z2`-against-`z1` path does not advance in x, so the per-column
//! decimation of [`super::chart`] cannot shorten it: it is thinned to at most
//! [`MAX_PATH_POINTS`] points by taking every `m`-th sample (`m = ceil(N / 4000)`).

use super::chart::{Axis, Curve, Figure, LegendEntry, LegendPosition, Panel};
use super::figures::{
    NamedFigure, controller_style, controller_title, max_abs, status_note, time_axis,
};
use crate::signal::ExcitationQuantity;
use crate::sim::RunResult;

/// The target `z1` and the 45° line: dark grey, dashed (as the references of
/// [`super::structure`]).
const TARGET_COLOR: (u8, u8, u8) = (60, 60, 60);

/// The most points of a `z2`-against-`z1` path.
pub const MAX_PATH_POINTS: usize = 4000;

/// The PSD axis spans at most this many decades below the largest value (a noise floor at
/// rounding level would otherwise flatten the plot).
const PSD_DECADES: f64 = 12.0;

/// The factor from SI to plotted units of the excitation, and the unit.
fn scale_unit(q: ExcitationQuantity) -> (f64, &'static str) {
    match q {
        ExcitationQuantity::Displacement => (1e3, "mm"),
        ExcitationQuantity::Acceleration => (1.0, "m/s²"),
    }
}

fn letter(i: usize) -> char {
    (b'a' + (i % 26) as u8) as char
}

fn series(t: &[f64], v: &[f64], s: f64) -> Vec<(f64, f64)> {
    t.iter().zip(v).map(|(&t, &v)| (t, v * s)).collect()
}

/// The path `(a_k, b_k)` scaled by `s`, every `m`-th point with `m` such that at most
/// [`MAX_PATH_POINTS`] remain (the last point always kept).
pub fn thinned_path(a: &[f64], b: &[f64], s: f64) -> Vec<(f64, f64)> {
    let n = a.len().min(b.len());
    if n == 0 {
        return Vec::new();
    }
    let m = n.div_ceil(MAX_PATH_POINTS).max(1);
    let mut out: Vec<(f64, f64)> = (0..n).step_by(m).map(|k| (a[k] * s, b[k] * s)).collect();
    if !(n - 1).is_multiple_of(m) {
        out.push((a[n - 1] * s, b[n - 1] * s));
    }
    out
}

/// The synchronization of one controller's run: per channel, `z1_i` and `z2_i` over time
/// (left) and `z2_i` against `z1_i` with the 45° line (right); all panels on one mm scale.
pub fn sync_figure(r: &RunResult) -> Figure {
    let tr = &r.trace;
    let ny = tr.z1.len().min(tr.z2.len());
    let m = 1e3 * max_abs(tr.z1.iter().chain(tr.z2.iter()));
    let v = Axis::symmetric(m);
    let x = time_axis(std::slice::from_ref(r));
    let (color, _) = controller_style(r.controller);
    let mut panels = Vec::with_capacity(2 * ny);
    for i in 0..ny {
        let ch = i + 1;
        let target = Curve {
            label: None,
            points: series(&tr.t, &tr.z1[i], 1e3),
            color: TARGET_COLOR,
            dashed: true,
            width: 2,
        };
        let measured = Curve {
            label: None,
            points: series(&tr.t, &tr.z2[i], 1e3),
            color,
            dashed: false,
            width: 2,
        };
        panels.push(Panel {
            title: format!(
                "({}) z_{{1}},_{{{ch}}} and z_{{2}},_{{{ch}}} over time",
                letter(2 * i)
            ),
            x_label: "time t (s)".into(),
            y_label: format!("z_{{1}},_{{{ch}}}, z_{{2}},_{{{ch}}} (mm)"),
            x,
            y: v,
            curves: vec![target, measured],
            legend: LegendPosition::UpperRight,
        });
        let diagonal = Curve {
            label: None,
            points: vec![(v.lo, v.lo), (v.hi, v.hi)],
            color: TARGET_COLOR,
            dashed: true,
            width: 2,
        };
        let path = Curve {
            label: None,
            points: thinned_path(&tr.z1[i], &tr.z2[i], 1e3),
            color,
            dashed: false,
            width: 2,
        };
        panels.push(Panel {
            title: format!(
                "({}) z_{{2}},_{{{ch}}} against z_{{1}},_{{{ch}}} (dashed: perfect synchronization)",
                letter(2 * i + 1)
            ),
            x_label: format!("numerical substructure z_{{1}},_{{{ch}}} (mm)"),
            y_label: format!("physical substructure z_{{2}},_{{{ch}}} (mm)"),
            x: v,
            y: v,
            curves: vec![diagonal, path],
            legend: LegendPosition::UpperLeft,
        });
    }
    let rows = ny.max(1);
    Figure {
        title: format!(
            "Synchronization, {}{}",
            controller_title(r.controller),
            status_note(r)
        ),
        rows,
        cols: 2,
        panels,
        size: (1500, 150 + 430 * rows as u32),
        legend: vec![
            LegendEntry {
                label: "target z_{1} (numerical substructure); 45° line".into(),
                color: TARGET_COLOR,
                dashed: true,
                width: 2,
            },
            LegendEntry {
                label: format!(
                    "measured z_{{2}} (physical substructure), {}",
                    r.controller.id()
                ),
                color,
                dashed: false,
                width: 2,
            },
        ],
    }
}

/// The excitation `d_i(t)` of the run (every controller sees the same), one panel per
/// channel, one y axis; `None` without samples.
pub fn excitation_figure(results: &[RunResult], q: ExcitationQuantity) -> Option<Figure> {
    let r = results.iter().max_by_key(|r| r.trace.len())?;
    if r.trace.is_empty() || r.trace.d.is_empty() {
        return None;
    }
    let (s, unit) = scale_unit(q);
    let y = Axis::symmetric(s * max_abs(&r.trace.d));
    let x = time_axis(results);
    let panels: Vec<Panel> = r
        .trace
        .d
        .iter()
        .enumerate()
        .map(|(j, d)| Panel {
            title: format!(
                "({}) excitation d_{{{}}} (peak {:.4} {unit})",
                letter(j),
                j + 1,
                s * max_abs([d])
            ),
            x_label: "time t (s)".into(),
            y_label: format!("d_{{{}}} ({unit})", j + 1),
            x,
            y,
            curves: vec![Curve {
                label: None,
                points: series(&r.trace.t, d, s),
                color: TARGET_COLOR,
                dashed: false,
                width: 2,
            }],
            legend: LegendPosition::UpperRight,
        })
        .collect();
    let rows = panels.len().max(1);
    let what = match q {
        ExcitationQuantity::Displacement => "displacement",
        ExcitationQuantity::Acceleration => "ground acceleration",
    };
    Some(Figure {
        title: format!("Excitation d ({what}), the same for every controller"),
        rows,
        cols: 1,
        panels,
        size: (1200, 120 + 260 * rows as u32),
        legend: Vec::new(),
    })
}

/// The Welch PSD of `y_i` of every controller with a spectrum, one log-log panel per
/// channel from the first non-zero frequency `1 / (n ts)` to Nyquist `1 / (2 ts)`;
/// `None` when no run has a spectrum.
pub fn error_spectrum_figure(results: &[RunResult]) -> Option<Figure> {
    let with: Vec<&RunResult> = results.iter().filter(|r| r.spectrum.is_some()).collect();
    let first = with.first()?.spectrum.as_ref()?;
    let ny = with
        .iter()
        .filter_map(|r| r.spectrum.as_ref().map(|s| s.psd.len()))
        .max()
        .unwrap_or(0);
    let (f_lo, f_hi) = (
        first.freq_hz.get(1).copied().unwrap_or(1.0),
        first.freq_hz.last().copied().unwrap_or(10.0),
    );
    let x = if f_hi > f_lo {
        Axis::log(f_lo, f_hi)
    } else {
        Axis::log(0.1, 10.0)
    };
    let mut panels = Vec::with_capacity(ny);
    for i in 0..ny {
        let curves: Vec<Curve> = with
            .iter()
            .filter_map(|r| {
                let sp = r.spectrum.as_ref()?;
                let p = sp.psd.get(i)?;
                let (color, dashed) = controller_style(r.controller);
                Some(Curve {
                    label: None,
                    points: sp
                        .freq_hz
                        .iter()
                        .zip(p)
                        .skip(1)
                        .map(|(&f, &v)| (f, 1e6 * v))
                        .collect(),
                    color,
                    dashed,
                    width: 2,
                })
            })
            .collect();
        let mut y = Axis::log_covering(curves.iter().flat_map(|c| c.points.iter().map(|p| &p.1)));
        y.lo = y.lo.max(y.hi * 10f64.powf(-PSD_DECADES));
        panels.push(Panel {
            title: format!("({}) PSD of y_{{{}}}", letter(i), i + 1),
            x_label: "frequency f (Hz)".into(),
            y_label: format!("PSD of y_{{{}}} (mm²/Hz)", i + 1),
            x,
            y,
            curves,
            legend: LegendPosition::LowerLeft,
        });
    }
    let rows = panels.len().max(1);
    Some(Figure {
        title: format!(
            "Error spectrum (Welch PSD of y): Hann, {} samples per segment, {} segments, df {:.3} Hz",
            first.nperseg, first.segments, f_lo
        ),
        rows,
        cols: 1,
        panels,
        size: (1200, 150 + 330 * rows as u32),
        legend: with
            .iter()
            .map(|r| {
                let (color, dashed) = controller_style(r.controller);
                LegendEntry {
                    label: controller_title(r.controller).to_string(),
                    color,
                    dashed,
                    width: 2,
                }
            })
            .collect(),
    })
}

/// Why a run's figures have no error spectrum, or a controller is missing from it (for
/// the report's notes); `None` when every run has one.
pub fn spectrum_note(results: &[RunResult]) -> Option<String> {
    let missing: Vec<&str> = results
        .iter()
        .filter(|r| r.spectrum.is_none())
        .map(|r| r.controller.id())
        .collect();
    if missing.is_empty() {
        None
    } else if missing.len() == results.len() {
        Some(format!(
            "No error-spectrum plot: the run is shorter than one Welch segment ({} samples).",
            crate::sim::MIN_NPERSEG
        ))
    } else {
        Some(format!(
            "Not in the error-spectrum plot (stopped before one whole Welch segment): {}.",
            missing.join(", ")
        ))
    }
}

/// The figures of this module: `sync-<controller>` per controller, `excitation` and
/// `error-spectrum` (when a run has a spectrum).
pub fn view_figures(results: &[RunResult], excitation: ExcitationQuantity) -> Vec<NamedFigure> {
    let mut out = Vec::new();
    for r in results {
        out.push(NamedFigure {
            stem: format!("sync-{}", r.controller.id()),
            caption: format!(
                "Synchronization of {}: the physical substructure's z2 against the numerical \
                 substructure's z1, over time and against each other (on the dashed 45° line \
                 the two are synchronized).",
                controller_title(r.controller)
            ),
            figure: sync_figure(r),
        });
    }
    if let Some(figure) = excitation_figure(results, excitation) {
        out.push(NamedFigure {
            stem: "excitation".into(),
            caption: "The excitation d of every channel over time.".into(),
            figure,
        });
    }
    if let Some(figure) = error_spectrum_figure(results) {
        out.push(NamedFigure {
            stem: "error-spectrum".into(),
            caption: "Welch power spectral density of the DSS error y of each controller \
                      (periodic Hann window, 50 % overlap, segment means removed), up to \
                      the Nyquist frequency."
                .into(),
            figure,
        });
    }
    out
}
