//! `adaptation-<controller>`: the learned parameters of an adaptive row over the run, from
//! its [`AdaptationHistory`](crate::sim::AdaptationHistory) (decimated: at most
//! [`ADAPTATION_ROWS`](crate::sim::ADAPTATION_ROWS) rows plus the last sample).
//!
//! - An NN row (`lqr-nn-emod`, `lqr-nn-param-error`, `lqr-nn-composite`, `lqr-nn-inverse`):
//!   (a) the weight norm `‖W‖_F`; (b) the [`LEADING`] weights of largest peak `|w|` over the
//!   run (named `w<i>_<j>` as in the CSV: basis function `i`, output `j`); (c) the guard's fade
//!   factor `uf_active` when it left 1 during the run (otherwise the figure title says so).
//! - The ATS row: one panel per coefficient, `a0` (1), `a1` (ms) and `a2` (ms²), one curve
//!   per channel.

use super::chart::{Axis, Curve, Figure, LegendPosition, Panel};
use super::figures::{NamedFigure, controller_style, controller_title};
use crate::sim::{AdaptationHistory, AdaptedParameters, RunResult};

/// Number of individual weights drawn in panel (b) of an NN row.
pub const LEADING: usize = 4;

// distinct colours for the individual weights and channels
use super::compare_figures::TAB10 as PALETTE;

fn letter(i: usize) -> char {
    (b'a' + (i % 26) as u8) as char
}

fn points(t: &[f64], v: &[f64], s: f64) -> Vec<(f64, f64)> {
    t.iter().zip(v).map(|(&t, &v)| (t, v * s)).collect()
}

fn time_axis(h: &AdaptationHistory) -> Axis {
    let end = h.t.last().copied().unwrap_or(0.0);
    Axis::linear(0.0, if end > 0.0 { end } else { 1.0 })
}

fn panel(title: String, y_label: &str, x: Axis, curves: Vec<Curve>) -> Panel {
    let y = Axis::covering(
        curves.iter().flat_map(|c| c.points.iter().map(|p| &p.1)),
        false,
    );
    Panel {
        title,
        x_label: "time t (s)".into(),
        y_label: y_label.into(),
        x,
        y,
        curves,
        legend: LegendPosition::UpperRight,
    }
}

fn line(label: Option<String>, points: Vec<(f64, f64)>, color: (u8, u8, u8)) -> Curve {
    Curve {
        label,
        points,
        color,
        dashed: false,
        width: 2,
    }
}

/// The indices of the `n` parameters with the largest peak `|value|` over the history (the
/// lower index first among equals), in index order.
pub fn leading_parameters(h: &AdaptationHistory, n: usize) -> Vec<usize> {
    let peak = |c: &[f64]| c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut idx: Vec<usize> = (0..h.values.len()).collect();
    idx.sort_by(|&a, &b| {
        peak(&h.values[b])
            .total_cmp(&peak(&h.values[a]))
            .then(a.cmp(&b))
    });
    idx.truncate(n);
    idx.sort_unstable();
    idx
}

/// The figure of `r`'s learned parameters (module docs); `None` for a row that does not
/// adapt or recorded nothing.
pub fn adaptation_figure(r: &RunResult) -> Option<Figure> {
    let h = r.adaptation.as_ref().filter(|h| !h.is_empty())?;
    let x = time_axis(h);
    let names = h.kind.names();
    let (own, _) = controller_style(r.controller);
    let mut note = String::new();
    let panels: Vec<Panel> = match h.kind {
        AdaptedParameters::Weights { .. } => {
            let mut panels = vec![panel(
                format!(
                    "(a) weight norm ‖W‖_{{F}} (final {:.4e})",
                    h.weight_norm.last().copied().unwrap_or(0.0)
                ),
                "‖W‖_{F}",
                x,
                vec![line(None, points(&h.t, &h.weight_norm, 1.0), own)],
            )];
            let lead = leading_parameters(h, LEADING);
            let curves = lead
                .iter()
                .enumerate()
                .map(|(n, &i)| {
                    line(
                        Some(names[i].clone()),
                        points(&h.t, &h.values[i], 1.0),
                        PALETTE[n % PALETTE.len()],
                    )
                })
                .collect();
            panels.push(panel(
                format!(
                    "(b) the {} of {} weights with the largest peak |w|",
                    lead.len(),
                    names.len()
                ),
                "w",
                x,
                curves,
            ));
            if h.uf_active.iter().any(|&a| a != 1.0) {
                let mut p = panel(
                    "(c) guard: fade factor uf_active of u_{f}".into(),
                    "uf_active",
                    x,
                    vec![line(None, points(&h.t, &h.uf_active, 1.0), own)],
                );
                p.y = Axis::linear(-0.05, 1.05);
                panels.push(p);
            } else {
                note = " (u_{f} never faded)".into();
            }
            panels
        }
        AdaptedParameters::AtsCoefficients { channels } => [
            ("a0", "a_{0} (1)", 1.0),
            ("a1", "a_{1} (ms)", 1e3),
            ("a2", "a_{2} (ms²)", 1e6),
        ]
        .iter()
        .enumerate()
        .map(|(a, &(name, label, scale))| {
            let curves = (0..channels)
                .map(|c| {
                    line(
                        (channels > 1).then(|| format!("channel {}", c + 1)),
                        points(&h.t, &h.values[3 * c + a], scale),
                        PALETTE[c % PALETTE.len()],
                    )
                })
                .collect();
            panel(
                format!("({}) coefficient {name}", letter(a)),
                label,
                x,
                curves,
            )
        })
        .collect(),
    };
    let status = super::figures::status_note(r);
    let rows = panels.len();
    Some(Figure {
        title: format!(
            "Adaptation, {}{note}{status} (every {} samples)",
            controller_title(r.controller),
            h.stride
        ),
        rows,
        cols: 1,
        panels,
        size: (1200, 120 + 280 * rows as u32),
        legend: Vec::new(),
    })
}

/// `adaptation-<controller>` of every adaptive row of `results`.
pub fn adaptation_figures(results: &[RunResult]) -> Vec<NamedFigure> {
    results
        .iter()
        .filter_map(|r| {
            let figure = adaptation_figure(r)?;
            let caption = match r.adaptation.as_ref().map(|h| h.kind) {
                Some(AdaptedParameters::AtsCoefficients { .. }) => format!(
                    "ATS coefficients a0, a1, a2 of {} over the run (adaptation-{}.csv).",
                    controller_title(r.controller),
                    r.controller.id()
                ),
                _ => format!(
                    "Learned weights of {} over the run: the norm ||W||_F, the {LEADING} weights \
                     of largest peak and, where the guard faded u_f, its fade factor \
                     (adaptation-{}.csv).",
                    controller_title(r.controller),
                    r.controller.id()
                ),
            };
            Some(NamedFigure {
                stem: format!("adaptation-{}", r.controller.id()),
                caption,
                figure,
            })
        })
        .collect()
}
