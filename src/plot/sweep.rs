//! The figure of a sweep: the empirical CDF of the ISE totals per controller
//! ([`crate::sweep::cdf`]), in the style of the run figures: the controllers' colours and
//! dashes and names ([`controller_style`], [`controller_title`]; the legend in the lower
//! right, where the curves have risen), the bundled font, ticks of
//! [`super::chart`], both files written atomically by [`Figure::write`].
//!
//! x: ISE total `∫ (y_1² + ... + y_n²) dt` (m² s), logarithmic; y: fraction of the samples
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
            }
        })
        .collect();
    Figure {
        title: format!("ISE total over {n} samples: empirical CDF per controller"),
        rows: 1,
        cols: 1,
        panels: vec![Panel {
            title: "fraction of the samples with ISE total ≤ x (further left is better)".into(),
            x_label: "ISE total ∫ Σ y_i² dt (m² s), log scale".into(),
            y_label: "fraction of samples".into(),
            x: Axis::log(lo, hi),
            y: Axis::linear(0.0, 1.02),
            curves,
            legend: LegendPosition::LowerRight,
        }],
        size: (1200, 640),
        legend: Vec::new(),
    }
}
