//! The ISE distribution of a sweep per controller, as data: the empirical CDF of the ISE
//! totals (drawn by [`crate::plot::sweep`], in the run figures' style).
//!
//! For a controller with `ok` ISE totals `x_(1) <= ... <= x_(m)` out of `N` samples the
//! curve is `F(x) = #{i : x_(i) <= x} / N`, a staircase. Diverged and failed samples count as
//! infinitely bad, so a curve that ends below 1 shows the fraction of failures. Curves further
//! left are better; a curve left of another everywhere is better on every quantile.

use super::table::SweepTable;

/// The ISE distribution plot (PNG) of a sweep directory.
pub const CDF_PNG: &str = "sweep-ise-cdf.png";
/// The ISE distribution plot (SVG) of a sweep directory.
pub const CDF_SVG: &str = "sweep-ise-cdf.svg";
/// The file stem of both.
pub const CDF_STEM: &str = "sweep-ise-cdf";

/// The empirical CDF of one controller's ISE totals.
#[derive(Debug, Clone, PartialEq)]
pub struct IseCdf {
    /// Controller id.
    pub controller: String,
    /// Staircase points `(ISE total (m² s), fraction of samples)`, from `(lo, 0)` to
    /// `(hi, m / N)`.
    pub points: Vec<(f64, f64)>,
    /// Samples of this controller, `N`.
    pub samples: usize,
    /// Samples that are not `ok` (diverged or failed), `N - m`.
    pub not_ok: usize,
}

/// The CDF of every controller of `table`, in the table's order, and the x range
/// `[lo, hi]` (the smallest and largest positive ISE total, widened by 1.5; `[1e-9, 1e-3]`
/// without any).
pub fn ise_cdfs(table: &SweepTable) -> (Vec<IseCdf>, f64, f64) {
    let ny = table.n_outputs;
    let mut all: Vec<f64> = Vec::new();
    let mut per: Vec<(String, Vec<f64>, usize)> = Vec::new();
    for c in &table.controllers {
        let rows: Vec<_> = table.rows.iter().filter(|r| &r.controller == c).collect();
        let mut x: Vec<f64> = rows
            .iter()
            .filter_map(|r| r.ise_total(ny))
            .filter(|v| *v > 0.0)
            .collect();
        x.sort_by(f64::total_cmp);
        all.extend_from_slice(&x);
        per.push((c.clone(), x, rows.len()));
    }
    let (mut lo, mut hi) = all
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    if !lo.is_finite() || hi <= 0.0 {
        (lo, hi) = (1e-9, 1e-3);
    }
    let (lo, hi) = (lo / 1.5, hi * 1.5);
    let cdfs = per
        .into_iter()
        .map(|(controller, x, n)| {
            let nf = n.max(1) as f64;
            let mut points = vec![(lo, 0.0)];
            for (i, v) in x.iter().enumerate() {
                points.push((*v, i as f64 / nf));
                points.push((*v, (i + 1) as f64 / nf));
            }
            points.push((hi, x.len() as f64 / nf));
            IseCdf {
                controller,
                points,
                samples: n,
                not_ok: n - x.len(),
            }
        })
        .collect();
    (cdfs, lo, hi)
}
