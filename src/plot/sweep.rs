//! The figure of a sweep: the empirical CDF of the ISE totals per controller
//! ([`crate::sweep::cdf`]), in the style of the run figures: the controllers' colours and
//! dashes and names ([`controller_style`], [`controller_title`]; the legend in the lower
//! right, where the curves have risen), the bundled font, ticks of
//! [`super::chart`], both files written atomically by [`Figure::write`].
//!
//! x: ISE total `∫ (y_1² + ... + y_n²) dt` (m² s), logarithmic when the samples' ISE totals
//! span more than a decade (the range of [`ise_cdfs`], widened by 1.5 each way, more than a
//! factor `10 · 1.5²`), else linear; y: fraction of the samples
//! with an ISE total `<= x` (diverged and failed samples never count, so a curve ending below
//! 1 shows the failures, also given in the legend).

use super::chart::{Axis, Curve, Figure, LegendPosition, Panel};
use super::figures::{controller_style, controller_title};
use crate::controller::ControllerKind;
use crate::sweep::SweepTable;
use crate::sweep::ise_cdfs;

/// Colours of controller ids that are no kind of this version (a `sweep.csv` written by
/// another one).
const OTHER: [(u8, u8, u8); 2] = [(140, 86, 75), (23, 190, 207)];

/// The ISE distribution figure of `table` (stem [`crate::sweep::CDF_STEM`]).
pub fn ise_cdf_figure(table: &SweepTable) -> Figure {
    let (cdfs, lo, hi) = ise_cdfs(table);
    // the range is the positive ISE totals widened by 1.5 each way
    let log = lo > 0.0 && hi > 10.0 * 1.5 * 1.5 * lo;
    let n = table.sample_indices().len();
    let curves: Vec<Curve> = cdfs
        .into_iter()
        .enumerate()
        .map(|(i, c)| {
            let kind = ControllerKind::from_id(&c.controller);
            let ((color, dashed), name) = match kind {
                Some(k) => (
                    controller_style(k),
                    format!("{} ({})", controller_title(k), c.controller),
                ),
                None => ((OTHER[i % OTHER.len()], false), c.controller.clone()),
            };
            let label = if c.not_ok > 0 {
                format!("{name}: {} of {} not ok", c.not_ok, c.samples)
            } else {
                name
            };
            Curve {
                label: Some(label),
                points: c.points,
                color,
                dashed,
                width: 2,
            }
        })
        .collect();
    Figure {
        title: format!("ISE total over {n} samples: empirical CDF per controller"),
        rows: 1,
        cols: 1,
        panels: vec![Panel {
            title: "fraction of the samples with ISE total ≤ x (further left is better)".into(),
            x_label: if log {
                "ISE total ∫ Σ y_{i}² dt (m² s), log scale".into()
            } else {
                "ISE total ∫ Σ y_{i}² dt (m² s)".into()
            },
            y_label: "fraction of samples".into(),
            x: if log {
                Axis::log(lo, hi)
            } else {
                Axis::linear(lo, hi)
            },
            y: Axis::linear(0.0, 1.02),
            curves,
            legend: LegendPosition::LowerRight,
        }],
        size: (1200, 640),
        legend: Vec::new(),
    }
}
