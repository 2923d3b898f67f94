//! The ISE distribution of a sweep per controller: empirical CDF on a log ISE axis.
//!
//! For a controller with `ok` ISE totals `x_(1) <= ... <= x_(m)` out of `N` samples the
//! curve is `F(x) = #{i : x_(i) <= x} / N`, drawn as a staircase. Diverged and failed samples
//! count as infinitely bad, so a curve that ends below 1 shows the fraction of failures (also
//! given in the legend). Curves further left are better; a curve left of another everywhere
//! is better on every quantile.
//!
//! Drawn with plotters; text uses DejaVu Sans, embedded from `assets/fonts/DejaVuSans.ttf` and
//! registered as `sans-serif`. PNG output is rendered to a temporary file in the target
//! directory and renamed over the target (atomic); SVG output is a string.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::SweepError;
use super::table::SweepTable;

/// The ISE distribution plot (PNG) of a sweep directory.
pub const CDF_PNG: &str = "sweep-ise-cdf.png";
/// The ISE distribution plot (SVG) of a sweep directory.
pub const CDF_SVG: &str = "sweep-ise-cdf.svg";

/// Plot size in pixels.
pub const SIZE: (u32, u32) = (900, 560);

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "the embedded DejaVu Sans font is invalid".to_string())
    })
    .clone()
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

struct Curve {
    label: String,
    points: Vec<(f64, f64)>,
}

/// The staircase points of each controller and the x range.
fn curves(table: &SweepTable) -> (Vec<Curve>, f64, f64) {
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
    let curves = per
        .into_iter()
        .map(|(c, x, n)| {
            let nf = n.max(1) as f64;
            let mut pts = vec![(lo, 0.0)];
            for (i, v) in x.iter().enumerate() {
                pts.push((*v, i as f64 / nf));
                pts.push((*v, (i + 1) as f64 / nf));
            }
            pts.push((hi, x.len() as f64 / nf));
            let bad = n - x.len();
            let label = if bad > 0 {
                format!("{c} ({bad} of {n} not ok)")
            } else {
                c
            };
            Curve { label, points: pts }
        })
        .collect();
    (curves, lo, hi)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    table: &SweepTable,
) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (curves, lo, hi) = curves(table);
    let n = table.sample_indices().len();
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!("ISE total over {n} samples: empirical CDF"),
            ("sans-serif", 22),
        )
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d((lo..hi).log_scale(), 0f64..1.02)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("ISE total (m² s), log scale")
        .y_desc("fraction of samples with ISE ≤ x")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.1}"))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    for (i, c) in curves.into_iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(c.points, color.stroke_width(2)))
            .map_err(e)?
            .label(c.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)
}

/// The plot as SVG text.
///
/// # Errors
/// [`SweepError::Plot`] when drawing fails.
pub fn cdf_svg(table: &SweepTable) -> Result<String, SweepError> {
    let fail = |message: String| SweepError::Plot {
        path: CDF_SVG.into(),
        message,
    };
    register_font().map_err(fail)?;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, SIZE).into_drawing_area();
        draw(&root, table).map_err(fail)?;
    }
    Ok(s)
}

/// Renders the plot as PNG to `path` (atomically: temporary file, `fsync`, rename).
///
/// # Errors
/// [`SweepError::Plot`] when drawing or encoding fails, [`SweepError::Io`] for the rename.
pub fn cdf_png(table: &SweepTable, path: &Path) -> Result<(), SweepError> {
    let fail = |message: String| SweepError::Plot {
        path: path.to_path_buf(),
        message,
    };
    register_font().map_err(fail)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}.png", std::process::id()));
    let result = (|| -> Result<(), SweepError> {
        {
            let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
            draw(&root, table).map_err(fail)?;
        }
        let io = |source| SweepError::Io {
            path: path.to_path_buf(),
            source,
        };
        std::fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
