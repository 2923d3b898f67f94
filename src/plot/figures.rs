//! The figures of a DSS test and of a design (the paper's Figs. 6-11).
//!
//! Units on the plots: displacements and DSS errors `y = z1 - z2` in mm (the traces are in
//! m); the NN compensation `u_f` in mm of actuator demand (`u` drives the actuators
//! `G_Ay = 43.6 / (s + 37.6)`, i.e. a displacement demand; the trace holds it in m);
//! running ISE `∫ y_i² dt` in mm² s; time in s; frequencies in Hz; phase in degrees.
//!
//! | stem | content | paper |
//! |---|---|---|
//! | `dss-error-y<i>` | `y_i(t)`, one panel per controller, the same y axis on every panel | Figs. 7, 8 |
//! | `compensation-<controller>` | `u_f1(t), u_f2(t)` of an NN controller (one y axis per figure, peaks in the titles) | Figs. 9, 10 |
//! | `ise` | running ISE of each channel and of their sum, all controllers on each panel | Fig. 11 |
//! | `error-vs-frequency` | sliding-window RMS of `y_i` against the chirp's instantaneous frequency, absolute and relative to the RMS of `d_i` | Sec. IV-B text |
//! | `sync-<controller>`, `excitation`, `error-spectrum` | see [`super::views`] | - |
//! | `bode-K` | gain (dB, `20 log10 |K|`) and phase of every entry of `K_y` (solid) and `K_d` (dashed) | Fig. 6 |
//!
//! `error-vs-frequency` exists only for chirp excitations. The window (see
//! [`error_vs_frequency_figure`]) is `T_w = min(2 / f_min, T / 4)` (two periods of the
//! slowest frequency), stepped by `T_w / 20`; each window is placed at the frequency
//! `f(t_c - τ_i)` of channel `i`'s delayed sweep at the window centre `t_c`. Windows that
//! start before the channel's sweep has reached 10 % of its final amplitude are left out
//! (the relative error there is sensor noise over a vanishing excitation).

use nalgebra::{Complex, DMatrix};

use super::PlotError;
use super::chart::{Axis, Curve, Figure, LegendEntry, LegendPosition, Panel};
use crate::controller::ControllerKind;
use crate::signal::ExcitationQuantity;
use crate::signal::{Chirp, Excitation};
use crate::sim::RunResult;

/// A figure with the file stem it is written under and a caption for the report.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedFigure {
    /// File stem (`<stem>.png`, `<stem>.svg`).
    pub stem: String,
    /// One-sentence caption.
    pub caption: String,
    /// The figure.
    pub figure: Figure,
}

/// Colour and dash of a controller's curves, the same in every figure (the kind's
/// [`ControllerSpec::style`](crate::controller::ControllerSpec::style)): `lqr` blue solid,
/// `lqr-nn-emod` red dashed, `lqr-nn-param-error` green solid, `lqr-nn-composite` purple solid,
/// `pi-lead` orange dashed, `ideal` grey dashed.
pub fn controller_style(c: ControllerKind) -> ((u8, u8, u8), bool) {
    c.spec().style()
}

/// A readable name of a controller for titles and legends.
pub fn controller_title(c: ControllerKind) -> &'static str {
    c.spec().title()
}

/// ` - diverged at t = 1.234 s` (or `limit`) for a run that stopped early, empty otherwise:
/// the suffix of a figure's title.
pub(crate) fn status_note(r: &RunResult) -> String {
    match (r.status.stop_label(), r.status.stopped_at()) {
        (Some(label), Some(t)) => format!(" - {label} at t = {t:.3} s"),
        _ => String::new(),
    }
}

fn curve(c: ControllerKind, label: bool, points: Vec<(f64, f64)>) -> Curve {
    let (color, dashed) = controller_style(c);
    Curve {
        label: label.then(|| controller_title(c).to_string()),
        points,
        color,
        dashed,
        width: 2,
    }
}

/// Single-curve panels of dense oscillations: a dash pattern only hides the signal.
fn solid(mut c: Curve) -> Curve {
    c.dashed = false;
    c
}

/// The figure legend of the controllers of `results` (their colours and dashes).
pub fn controller_legend(results: &[RunResult]) -> Vec<LegendEntry> {
    results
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
        .collect()
}

fn letter(i: usize) -> char {
    (b'a' + (i % 26) as u8) as char
}

/// The time axis of `results`: 0 to the last sample of the longest run.
pub(super) fn time_axis(results: &[RunResult]) -> Axis {
    let end = results
        .iter()
        .filter_map(|r| r.trace.t.last().copied())
        .fold(0.0, f64::max);
    Axis::linear(0.0, if end > 0.0 { end } else { 1.0 })
}

/// The largest finite `|v|` over `series`.
pub(super) fn max_abs<'a>(series: impl IntoIterator<Item = &'a Vec<f64>>) -> f64 {
    series
        .into_iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0, |m: f64, v| m.max(v.abs()))
}

fn scaled(t: &[f64], v: &[f64], s: f64) -> Vec<(f64, f64)> {
    t.iter().zip(v).map(|(&t, &v)| (t, v * s)).collect()
}

/// Figs. 7/8: DSS error `y_channel` (0-based) of every controller, one panel each, all
/// panels on the same y axis.
pub fn dss_error_figure(results: &[RunResult], channel: usize) -> Figure {
    let ch = channel + 1;
    let y_axis =
        Axis::symmetric(1e3 * max_abs(results.iter().filter_map(|r| r.trace.y.get(channel))));
    let x = time_axis(results);
    let panels = results
        .iter()
        .enumerate()
        .map(|(i, r)| Panel {
            title: format!(
                "({}) {}{}",
                letter(i),
                controller_title(r.controller),
                status_note(r)
            ),
            x_label: "time t (s)".into(),
            y_label: format!("y_{{{ch}}} (mm)"),
            x,
            y: y_axis,
            curves: r
                .trace
                .y
                .get(channel)
                .map(|y| {
                    vec![solid(curve(
                        r.controller,
                        false,
                        scaled(&r.trace.t, y, 1e3),
                    ))]
                })
                .unwrap_or_default(),
            legend: LegendPosition::UpperRight,
        })
        .collect::<Vec<_>>();
    let rows = panels.len().max(1);
    Figure {
        title: format!(
            "DSS error y_{{{ch}}} = z_{{1}},_{{{ch}}} − z_{{2}},_{{{ch}}} per controller (paper Fig. {})",
            6 + ch.min(2)
        ),
        rows,
        cols: 1,
        panels,
        size: (1200, 120 + 270 * rows as u32),
        legend: Vec::new(),
    }
}

/// Figs. 9/10: the compensation signals `u_f` of one NN controller, one panel per
/// channel, all panels on one symmetric y axis; each panel title gives the channel's peak
/// `|u_f|` (the controllers differ by an order of magnitude, so each figure has its own
/// scale).
pub fn compensation_figure(r: &RunResult) -> Figure {
    let axis = Axis::symmetric(1e3 * max_abs(&r.trace.uf));
    let x = time_axis(std::slice::from_ref(r));
    let panels: Vec<Panel> = r
        .trace
        .uf
        .iter()
        .enumerate()
        .map(|(j, uf)| Panel {
            title: format!(
                "({}) compensation signal u_{{f{}}} (peak {:.3} mm)",
                letter(j),
                j + 1,
                1e3 * max_abs([uf])
            ),
            x_label: "time t (s)".into(),
            y_label: format!("u_{{f{}}} (mm demand)", j + 1),
            x,
            y: axis,
            curves: vec![solid(curve(
                r.controller,
                false,
                scaled(&r.trace.t, uf, 1e3),
            ))],
            legend: LegendPosition::UpperRight,
        })
        .collect();
    let rows = panels.len().max(1);
    let fig = r.controller.spec().paper_figure();
    Figure {
        title: format!(
            "NN compensation, {}{}{}",
            controller_title(r.controller),
            status_note(r),
            fig
        ),
        rows,
        cols: 1,
        panels,
        size: (1200, 120 + 280 * rows as u32),
        legend: Vec::new(),
    }
}

/// Fig. 11: running ISE `∫_0^t y_i² dt` of each channel and of their sum, every controller
/// on each panel (the trace's running ISE, integrated at the full rate, in mm² s).
pub fn ise_figure(results: &[RunResult]) -> Figure {
    let ny = results.iter().map(|r| r.trace.y.len()).max().unwrap_or(0);
    // running[r][i]: running ISE of controller r, channel i (mm^2 s); last entry the sum
    let mut running: Vec<Vec<Vec<f64>>> = Vec::with_capacity(results.len());
    for r in results {
        let mut per = Vec::with_capacity(ny + 1);
        let mut total = vec![0.0; r.trace.len()];
        for mut out in r.trace.ise.iter().cloned() {
            for (tot, v) in total.iter_mut().zip(&mut out) {
                *v *= 1e6;
                *tot += *v;
            }
            per.push(out);
        }
        per.push(total);
        running.push(per);
    }
    let x = time_axis(results);
    let panels = (0..=ny)
        .map(|i| {
            let name = if i < ny {
                format!("y_{{{}}}", i + 1)
            } else {
                format!("y_{{1}} + ... + y_{{{ny}}}")
            };
            let curves: Vec<Curve> = results
                .iter()
                .zip(&running)
                .filter_map(|(r, per)| {
                    let v = per.get(i)?;
                    Some(curve(r.controller, false, scaled(&r.trace.t, v, 1.0)))
                })
                .collect();
            let finals: Vec<f64> = curves
                .iter()
                .filter_map(|c| c.points.last().map(|p| p.1))
                .collect();
            let y = ise_log_axis(&finals).unwrap_or_else(|| {
                Axis::covering(
                    curves.iter().flat_map(|c| c.points.iter().map(|p| &p.1)),
                    true,
                )
            });
            Panel {
                title: if i < ny {
                    format!("({}) running ISE of {name}", letter(i))
                } else {
                    format!("({}) total running ISE", letter(i))
                },
                x_label: "time t (s)".into(),
                y_label: if i < ny {
                    format!("ISE of {name} (mm² s)")
                } else {
                    "sum of ISEs (mm² s)".into()
                },
                x,
                y,
                curves,
                legend: LegendPosition::UpperLeft,
            }
        })
        .collect::<Vec<_>>();
    let rows = panels.len().max(1);
    Figure {
        title: "Integral squared DSS error, all controllers (paper Fig. 11)".into(),
        rows,
        cols: 1,
        panels,
        size: (1200, 150 + 270 * rows as u32),
        legend: controller_legend(results),
    }
}

/// How many decades below the smallest final ISE a log ISE axis starts: the running ISE
/// starts at 0, which a log axis cannot show, and its early growth is of no interest.
pub const ISE_LOG_DECADES_BELOW: f64 = 2.0;

/// The y axis of running ISEs whose rows (controllers, runs) end at `finals`: logarithmic
/// when every final value is positive and finite and they span more than a decade
/// (`max / min > 10`), from [`ISE_LOG_DECADES_BELOW`] decades below the smallest final value
/// (rounded down to a decade) to the decade above the largest; `None` otherwise (the caller
/// draws a linear axis from zero: rows that differ by less than a decade read better there).
pub fn ise_log_axis(finals: &[f64]) -> Option<Axis> {
    if finals.len() < 2 || !finals.iter().all(|v| v.is_finite() && *v > 0.0) {
        return None;
    }
    let lo = finals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finals.iter().copied().fold(0.0, f64::max);
    if hi <= 10.0 * lo {
        return None;
    }
    let a = lo.log10().floor() - ISE_LOG_DECADES_BELOW;
    let b = hi.log10().ceil().max(a + 1.0);
    Some(Axis::log(10f64.powf(a), 10f64.powf(b)))
}

/// RMS of `x` over windows of `window` samples starting at `0, step, 2 step, ...` (only
/// whole windows): `(start index, rms)` pairs. Computed from a running sum of squares, so
/// O(len) whatever the window.
pub fn sliding_rms(x: &[f64], window: usize, step: usize) -> Vec<(usize, f64)> {
    if window == 0 || step == 0 || x.len() < window {
        return Vec::new();
    }
    let mut prefix = Vec::with_capacity(x.len() + 1);
    let mut s = 0.0;
    prefix.push(0.0);
    for v in x {
        s += v * v;
        prefix.push(s);
    }
    (0..=x.len() - window)
        .step_by(step)
        .map(|k| {
            let ss = (prefix[k + window] - prefix[k]).max(0.0);
            (k, (ss / window as f64).sqrt())
        })
        .collect()
}

/// Error amplitude against the chirp's instantaneous frequency (see the module
/// documentation for the window). Top row: RMS of `y_i` (mm); bottom row: RMS of `y_i`
/// relative to the RMS of `d_i` over the same window (%). One column per channel, one
/// curve per controller.
pub fn error_vs_frequency_figure(results: &[RunResult], ts: f64, chirp: &Chirp) -> Figure {
    let duration = chirp.duration();
    let (fa, fb) = (chirp.frequency_hz(0.0), chirp.frequency_hz(duration));
    let (fmin, fmax) = (fa.min(fb), fa.max(fb));
    let tw = (2.0 / fmin).min(duration / 4.0);
    let window = ((tw / ts).round() as usize).max(2);
    let step = (window / 20).max(1);
    let a_final = chirp.envelope(duration);
    let ny = results.iter().map(|r| r.trace.y.len()).max().unwrap_or(0);
    let delays = chirp.delays();
    // curves[i] = (absolute, relative) for channel i
    let mut abs_curves: Vec<Vec<Curve>> = vec![Vec::new(); ny];
    let mut rel_curves: Vec<Vec<Curve>> = vec![Vec::new(); ny];
    for r in results {
        let tr = &r.trace;
        for i in 0..tr.y.len() {
            let tau = delays.get(i).copied().unwrap_or(0.0);
            let ry = sliding_rms(&tr.y[i], window, step);
            let rd = tr.d.get(i).map(|d| sliding_rms(d, window, step));
            let mut abs = Vec::new();
            let mut rel = Vec::new();
            for (n, &(k, rms_y)) in ry.iter().enumerate() {
                let t0 = tr.t[k] - tau;
                if t0 < 0.0 || chirp.envelope(t0) < 0.1 * a_final {
                    continue;
                }
                let f = chirp.frequency_hz(tr.t[k + window / 2] - tau);
                abs.push((f, 1e3 * rms_y));
                if let Some(rd) = &rd {
                    let rms_d = rd[n].1;
                    if rms_d > 0.0 {
                        rel.push((f, 100.0 * rms_y / rms_d));
                    }
                }
            }
            abs_curves[i].push(curve(r.controller, false, abs));
            rel_curves[i].push(curve(r.controller, false, rel));
        }
    }
    let x = Axis::linear(fmin, fmax);
    let x_label = |i: usize| format!("instantaneous chirp frequency f(t − τ_{{{}}}) (Hz)", i + 1);
    let mut panels = Vec::with_capacity(2 * ny);
    for (i, curves) in abs_curves.into_iter().enumerate() {
        let y = Axis::covering(
            curves.iter().flat_map(|c| c.points.iter().map(|p| &p.1)),
            true,
        );
        panels.push(Panel {
            title: format!(
                "({}) RMS of y_{{{}}} over {tw:.2} s windows",
                letter(i),
                i + 1
            ),
            x_label: x_label(i),
            y_label: format!("RMS y_{{{}}} (mm)", i + 1),
            x,
            y,
            curves,
            legend: LegendPosition::UpperLeft,
        });
    }
    for (i, curves) in rel_curves.into_iter().enumerate() {
        let y = Axis::covering(
            curves.iter().flat_map(|c| c.points.iter().map(|p| &p.1)),
            true,
        );
        panels.push(Panel {
            title: format!(
                "({}) RMS of y_{{{}}} relative to RMS of d_{{{}}}",
                letter(ny + i),
                i + 1,
                i + 1
            ),
            x_label: x_label(i),
            y_label: format!("RMS y_{{{}}} / RMS d_{{{}}} (%)", i + 1, i + 1),
            x,
            y,
            curves,
            legend: LegendPosition::UpperLeft,
        });
    }
    let cols = ny.max(1);
    Figure {
        title: format!("DSS error against excitation frequency (chirp {fa} → {fb} Hz)"),
        rows: 2,
        cols,
        panels,
        size: (700 * cols as u32, 930),
        legend: controller_legend(results),
    }
}

/// All figures of a run: `dss-error-y<i>` per channel, `compensation-<id>` per NN
/// controller, `ise`, a reference structure's figures (`super::structure`), the views of
/// `super::views` (`sync-<id>`, `excitation`, `error-spectrum`; `excitation` tells the unit
/// of `d`), and `error-vs-frequency` when `chirp` is given (chirp excitation).
pub fn run_figures(
    results: &[RunResult],
    ts: f64,
    chirp: Option<&Chirp>,
    excitation: ExcitationQuantity,
) -> Vec<NamedFigure> {
    let mut out = Vec::new();
    let ny = results.iter().map(|r| r.trace.y.len()).max().unwrap_or(0);
    for i in 0..ny {
        out.push(NamedFigure {
            stem: format!("dss-error-y{}", i + 1),
            caption: format!(
                "DSS error y{} over time, one panel per controller, same y axis (paper Fig. {}).",
                i + 1,
                7 + i.min(1)
            ),
            figure: dss_error_figure(results, i),
        });
    }
    for r in results.iter().filter(|r| r.nn.is_some()) {
        out.push(NamedFigure {
            stem: format!("compensation-{}", r.controller.id()),
            caption: format!(
                "NN compensation signals u_f of {} (its own scale; peaks in the panel titles).",
                controller_title(r.controller)
            ),
            figure: compensation_figure(r),
        });
    }
    out.push(NamedFigure {
        stem: "ise".into(),
        caption: "Running integral squared error of each channel and in total (paper Fig. 11)."
            .into(),
        figure: ise_figure(results),
    });
    out.extend(super::structure::structure_figures(results));
    out.extend(super::views::view_figures(results, excitation));
    if let Some(c) = chirp {
        out.push(NamedFigure {
            stem: "error-vs-frequency".into(),
            caption: "Sliding-window RMS of the DSS error against the chirp's instantaneous \
                      frequency, absolute and relative to the excitation (Sec. IV-B: NN \
                      compensation helps at low frequency)."
                .into(),
            figure: error_vs_frequency_figure(results, ts, c),
        });
    }
    out
}

/// Unwraps a phase sequence (degrees) so that consecutive values differ by at most 180°.
pub fn unwrap_degrees(phase: &mut [f64]) {
    let mut offset = 0.0;
    for k in 1..phase.len() {
        let prev = phase[k - 1];
        let mut cur = phase[k] + offset;
        while cur - prev > 180.0 {
            cur -= 360.0;
            offset -= 360.0;
        }
        while cur - prev < -180.0 {
            cur += 360.0;
            offset += 360.0;
        }
        phase[k] = cur;
    }
}

/// Fig. 6: gain in dB (`20 log10 |K|`, linear axis) and unwrapped phase of every entry `(i, j)` of `K_y` (solid) and
/// `K_d` (dashed) over `freq_hz`. Entry `(i, j)` occupies the gain panel in row `2 i`,
/// column `j` and the phase panel below it (the paper's layout for 2 x 2).
///
/// # Errors
/// [`PlotError::Figure`] if the responses do not have one matrix per frequency, or
/// `K_y` and `K_d` differ in shape.
pub fn bode_figure(
    freq_hz: &[f64],
    k_y: &[DMatrix<Complex<f64>>],
    k_d: &[DMatrix<Complex<f64>>],
) -> Result<Figure, PlotError> {
    let bad = |problem: String| PlotError::Figure {
        figure: "bode-K".into(),
        problem,
    };
    if k_y.len() != freq_hz.len() || k_d.len() != freq_hz.len() || freq_hz.is_empty() {
        return Err(bad(format!(
            "{} frequencies but {} K_y and {} K_d responses",
            freq_hz.len(),
            k_y.len(),
            k_d.len()
        )));
    }
    let shape = k_y[0].shape();
    if k_y.iter().chain(k_d).any(|g| g.shape() != shape) {
        return Err(bad("K_y and K_d responses differ in shape".into()));
    }
    let (p, m) = shape;
    let flo = freq_hz.iter().copied().fold(f64::INFINITY, f64::min);
    let fhi = freq_hz.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(flo > 0.0 && fhi > flo && fhi.is_finite()) {
        return Err(bad(format!(
            "frequencies must be positive, finite and not all equal, got {flo} ... {fhi} Hz"
        )));
    }
    let x = Axis::log(flo, fhi);
    let blue = (31, 119, 180);
    let red = (214, 39, 40);
    let mut panels = vec![None; 2 * p * m];
    for i in 0..p {
        for j in 0..m {
            let series = |resp: &[DMatrix<Complex<f64>>]| {
                let mag: Vec<(f64, f64)> = freq_hz
                    .iter()
                    .zip(resp)
                    .map(|(f, g)| (*f, 20.0 * g[(i, j)].norm().log10()))
                    .collect();
                let mut ph: Vec<f64> = resp
                    .iter()
                    .map(|g| g[(i, j)].im.atan2(g[(i, j)].re).to_degrees())
                    .collect();
                unwrap_degrees(&mut ph);
                let ph: Vec<(f64, f64)> = freq_hz.iter().copied().zip(ph).collect();
                (mag, ph)
            };
            let (my, py) = series(k_y);
            let (md, pd) = series(k_d);
            let name = format!("{}{}", i + 1, j + 1);
            let mk = |pts: Vec<(f64, f64)>, _who: &str, color, dashed| Curve {
                label: None,
                points: pts,
                color,
                dashed,
                width: 2,
            };
            let mag_curves = vec![mk(my, "y", blue, false), mk(md, "d", red, true)];
            let ph_curves = vec![mk(py, "y", blue, false), mk(pd, "d", red, true)];
            let mag_axis = Axis::covering(
                mag_curves
                    .iter()
                    .flat_map(|c| c.points.iter().map(|p| &p.1)),
                false,
            );
            let ph_axis = Axis::covering(
                ph_curves.iter().flat_map(|c| c.points.iter().map(|p| &p.1)),
                false,
            );
            panels[(2 * i) * m + j] = Some(Panel {
                title: format!("gain of K_{{y,{name}}} (solid), K_{{d,{name}}} (dashed)"),
                x_label: "frequency (Hz)".into(),
                y_label: format!("|K_{{{name}}}| (dB)"),
                x,
                y: mag_axis,
                curves: mag_curves,
                legend: LegendPosition::LowerLeft,
            });
            panels[(2 * i + 1) * m + j] = Some(Panel {
                title: format!("phase of K_{{y,{name}}}, K_{{d,{name}}}"),
                x_label: "frequency (Hz)".into(),
                y_label: format!("phase of K_{{{name}}} (deg)"),
                x,
                y: ph_axis,
                curves: ph_curves,
                legend: LegendPosition::LowerLeft,
            });
        }
    }
    let rows = 2 * p;
    Ok(Figure {
        title: "Bode plots of K_{y} (solid) and K_{d} (dashed) (paper Fig. 6)".into(),
        rows: rows.max(1),
        cols: m.max(1),
        panels: panels.into_iter().flatten().collect(),
        size: (700 * m.max(1) as u32, 110 + 330 * rows.max(1) as u32),
        legend: vec![
            LegendEntry {
                label: "K_{y} (feedback, from y)".into(),
                color: blue,
                dashed: false,
                width: 2,
            },
            LegendEntry {
                label: "K_{d} (feedforward, from d)".into(),
                color: red,
                dashed: true,
                width: 2,
            },
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sliding_rms_of_a_sine_and_a_step() {
        // a sine with 100 samples per period: window of one period has RMS 1/sqrt(2)
        let x: Vec<f64> = (0..1000)
            .map(|k| (2.0 * std::f64::consts::PI * k as f64 / 100.0).sin())
            .collect();
        let r = sliding_rms(&x, 100, 50);
        assert_eq!(r.len(), 19);
        for (_, v) in &r {
            assert!((v - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "{v}");
        }
        // a step 0 -> 2 at 10: windows of 4 from 8 see [0, 0, 2, 2] -> rms sqrt(2)
        let s: Vec<f64> = (0..20).map(|k| if k >= 10 { 2.0 } else { 0.0 }).collect();
        let r = sliding_rms(&s, 4, 1);
        assert_eq!(r[8], (8, 2f64.sqrt()));
        assert_eq!(r[0], (0, 0.0));
        assert_eq!(r[16], (16, 2.0));
        assert!(sliding_rms(&s, 21, 1).is_empty());
    }

    #[test]
    fn ise_axis_is_logarithmic_only_for_rows_spanning_more_than_a_decade() {
        // 3e-9 ... 4.5e-8: 15 times, a log axis from 1e-11 (two decades below 1e-9) to 1e-7
        let a = ise_log_axis(&[3e-9, 4.5e-8, 1e-8]).unwrap();
        assert!(a.log);
        assert!((a.lo / 1e-11 - 1.0).abs() < 1e-12 && (a.hi / 1e-7 - 1.0).abs() < 1e-12);
        // exactly a decade, or less: linear
        assert_eq!(ise_log_axis(&[1.0, 10.0]), None);
        assert_eq!(ise_log_axis(&[2.0, 3.0, 19.0]), None);
        // a zero, a negative or a non-finite row, or a single row: linear
        assert_eq!(ise_log_axis(&[0.0, 5.0]), None);
        assert_eq!(ise_log_axis(&[-1.0, 50.0]), None);
        assert_eq!(ise_log_axis(&[1.0, f64::INFINITY]), None);
        assert_eq!(ise_log_axis(&[1.0]), None);
        assert_eq!(ise_log_axis(&[]), None);
        // on a decade boundary: [1e-4, 1e-1] from 1e-2 and 1e-1
        let b = ise_log_axis(&[1e-2, 1e-1 + 1e-9]).unwrap();
        assert_eq!((b.lo, b.hi), (10f64.powf(-4.0), 1.0));
    }

    #[test]
    fn unwrap_removes_jumps() {
        let mut p = vec![170.0, 179.0, -178.0, -170.0, 175.0];
        unwrap_degrees(&mut p);
        assert_eq!(p, vec![170.0, 179.0, 182.0, 190.0, 175.0]);
    }
}
