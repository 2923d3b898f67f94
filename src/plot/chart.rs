//! A small figure description (panels of curves) and its rendering to PNG and SVG.
//!
//! A [`Figure`] is a title over a `rows x cols` grid of [`Panel`]s; each panel has a title,
//! axis labels (with units, supplied by the caller), an x and a y [`Axis`] (linear or
//! logarithmic) and [`Curve`]s (colour, solid or dashed, optional legend label).
//!
//! Rendering details:
//! - Ticks are computed by the private `ticks` module, not by plotters: linear axes get "nice" steps
//!   `{1, 2, 2.5, 5} x 10^k` (about 6 labels), logarithmic axes a label per decade and light
//!   grid lines at `2..9 x 10^k`. Logarithmic data are drawn as `log10` values on a linear
//!   coordinate, so points `<= 0` on a log axis are dropped.
//! - Long curves are decimated per pixel column of the plotting area: for each run of
//!   consecutive points falling in one column, the first, the minimum, the maximum and the
//!   last point are kept (in their order). Peaks survive, and a curve is never more than
//!   about four points per pixel column. Non-finite points are dropped.
//! - Values outside the axis range are clamped to it (a curve never spills out of its
//!   panel).
//! - Solid curves are drawn segment by segment: plotters fills a wide polyline as one
//!   polygon, which leaves holes where a dense oscillating curve doubles back.
//! - Text uses the font registered by [`super::register_fonts`] (DejaVu Sans, bundled), so
//!   no system font is needed. PNGs are encoded with the `png` crate from an in-memory RGB
//!   buffer; nothing touches the file system until [`Figure::write`], which writes both
//!   files atomically.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::ticks::{Ticked, tick_label, ticks};
use super::{FONT, PlotError};
use crate::io::atomic::write_atomic;

/// One axis: range in data units and scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Lower end (data units; `> 0` when `log`).
    pub lo: f64,
    /// Upper end (data units, `> lo`).
    pub hi: f64,
    /// Logarithmic (base 10) scale.
    pub log: bool,
}

impl Axis {
    /// A linear axis over `[lo, hi]`.
    pub fn linear(lo: f64, hi: f64) -> Self {
        Self { lo, hi, log: false }
    }

    /// A logarithmic axis over `[lo, hi]`, `0 < lo < hi`.
    pub fn log(lo: f64, hi: f64) -> Self {
        Self { lo, hi, log: true }
    }

    /// A linear axis symmetric about zero covering `max_abs` with 5 % head room
    /// (`[-1, 1]` when `max_abs` is zero or not finite).
    pub fn symmetric(max_abs: f64) -> Self {
        let m = if max_abs.is_finite() && max_abs > 0.0 {
            max_abs * 1.05
        } else {
            1.0
        };
        Self::linear(-m, m)
    }

    /// A linear axis covering the finite values of `values` with 5 % padding, starting at
    /// zero when `from_zero` (for non-negative quantities such as an ISE).
    pub fn covering<'a>(values: impl IntoIterator<Item = &'a f64>, from_zero: bool) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in values {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if from_zero {
            lo = lo.min(0.0);
        }
        if lo > hi {
            return Self::linear(0.0, 1.0);
        }
        if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
            let d = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
            return Self::linear(lo - d, hi + d);
        }
        let pad = 0.05 * (hi - lo);
        Self::linear(if from_zero && lo >= 0.0 { lo } else { lo - pad }, hi + pad)
    }

    /// A logarithmic axis covering the positive finite values of `values`, widened to whole
    /// decades (`[0.1, 10]` when there are none).
    pub fn log_covering<'a>(values: impl IntoIterator<Item = &'a f64>) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in values {
            if v.is_finite() && v > 0.0 {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if lo > hi {
            return Self::log(0.1, 10.0);
        }
        let (a, mut b) = (lo.log10().floor(), hi.log10().ceil());
        if b <= a {
            b = a + 1.0;
        }
        Self::log(10f64.powf(a), 10f64.powf(b))
    }

    /// The axis ends in drawing coordinates (`log10` for a log axis).
    pub(super) fn ends(&self) -> (f64, f64) {
        if self.log {
            (self.lo.log10(), self.hi.log10())
        } else {
            (self.lo, self.hi)
        }
    }

    /// A data value in drawing coordinates, `None` if it cannot be drawn.
    fn map(&self, v: f64) -> Option<f64> {
        if !v.is_finite() || (self.log && v <= 0.0) {
            return None;
        }
        let (a, b) = self.ends();
        let w = if self.log { v.log10() } else { v };
        Some(w.clamp(a.min(b), a.max(b)))
    }

    fn valid(&self) -> bool {
        self.lo.is_finite()
            && self.hi.is_finite()
            && self.hi > self.lo
            && (!self.log || self.lo > 0.0)
    }
}

/// One line in a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text; `None` keeps the curve out of the legend.
    pub label: Option<String>,
    /// Points `(x, y)` in data units, in drawing order (x monotone for the decimation to
    /// be effective).
    pub points: Vec<(f64, f64)>,
    /// Line colour (RGB).
    pub color: (u8, u8, u8),
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Line width in pixels (2 for most curves; 0 is drawn as 1).
    pub width: u32,
}

/// One chart of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// x-axis description, with unit.
    pub x_label: String,
    /// y-axis description, with unit.
    pub y_label: String,
    /// x axis.
    pub x: Axis,
    /// y axis.
    pub y: Axis,
    /// The lines.
    pub curves: Vec<Curve>,
    /// Where the legend goes (drawn only if some curve has a label).
    pub legend: LegendPosition,
}

/// Legend placement inside the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendPosition {
    /// Upper left corner.
    UpperLeft,
    /// Upper right corner.
    UpperRight,
    /// Lower left corner.
    LowerLeft,
    /// Lower right corner.
    LowerRight,
}

/// A titled grid of panels, rendered to PNG and SVG.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title over the whole figure.
    pub title: String,
    /// Grid rows.
    pub rows: usize,
    /// Grid columns.
    pub cols: usize,
    /// Panels, row by row (`rows * cols` at most).
    pub panels: Vec<Panel>,
    /// Size in pixels (PNG) or SVG user units.
    pub size: (u32, u32),
    /// A legend for the whole figure, drawn in one row under the title (empty: none).
    /// Use it instead of per-panel labels when the same curves appear on every panel.
    pub legend: Vec<LegendEntry>,
}

/// One entry of a figure legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// Text.
    pub label: String,
    /// Line colour (RGB).
    pub color: (u8, u8, u8),
    /// Dashed line.
    pub dashed: bool,
    /// Width of the curves it stands for (pixels; the sample is drawn one pixel wider).
    pub width: u32,
}

fn draw_legend_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let sample = 34;
    let widths: Vec<i32> = entries
        .iter()
        .map(|e| {
            let (w, _) = super::text::text_size(area, &e.label, 16.0);
            sample + 8 + w
        })
        .collect();
    let gap = 36;
    let total: i32 = widths.iter().sum::<i32>() + gap * (entries.len() as i32 - 1).max(0);
    let (w, h) = area.dim_in_pixel();
    let mut x = ((w as i32 - total) / 2).max(4);
    let y = h as i32 / 2;
    for (e, width) in entries.iter().zip(widths) {
        let style = RGBColor(e.color.0, e.color.1, e.color.2).stroke_width(e.width.max(1) + 1);
        if e.dashed {
            for k in 0..3 {
                let a = x + k * 13;
                area.draw(&PathElement::new(vec![(a, y), (a + 8, y)], style))?;
            }
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + sample, y)], style))?;
        }
        super::text::draw_text(
            area,
            &e.label,
            (x + sample + 8, y),
            16.0,
            (HPos::Left, VPos::Center),
            false,
        )?;
        x += width + gap;
    }
    Ok(())
}

/// Keeps first, min, max and last of each run of consecutive points in one pixel column
/// (see the module documentation). Points are in drawing coordinates.
pub(crate) fn decimate(points: &[(f64, f64)], x0: f64, x1: f64, columns: u32) -> Vec<(f64, f64)> {
    let cols = columns.max(1) as f64;
    let scale = cols / (x1 - x0);
    let col = |x: f64| ((x - x0) * scale).floor() as i64;
    let mut out = Vec::with_capacity(points.len().min(4 * columns as usize + 4));
    let mut i = 0;
    while i < points.len() {
        let c = col(points[i].0);
        let start = i;
        let (mut imin, mut imax) = (i, i);
        while i < points.len() && col(points[i].0) == c {
            if points[i].1 < points[imin].1 {
                imin = i;
            }
            if points[i].1 > points[imax].1 {
                imax = i;
            }
            i += 1;
        }
        let end = i - 1;
        let mut keep = [start, imin, imax, end];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(points[k]);
                last = k;
            }
        }
    }
    out
}

type Err = String;

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), Err> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    for (name, ax) in [("x", &p.x), ("y", &p.y)] {
        if !ax.valid() {
            return Err(format!(
                "panel '{}': invalid {name} axis [{}, {}]{}",
                p.title,
                ax.lo,
                ax.hi,
                if ax.log { " (log)" } else { "" }
            ));
        }
    }
    let (xa, xb) = p.x.ends();
    let (ya, yb) = p.y.ends();
    let xt = ticks(&p.x);
    let yt = ticks(&p.y);
    let y_label_width = yt
        .major
        .iter()
        .map(|v| tick_label(&p.y, yt.step, *v).chars().count())
        .max()
        .unwrap_or(4) as u32;
    // the caption as plotters' `caption` places it, drawn with subscripts (`super::text`)
    let (_, caption_h) = super::text::text_size(area, &p.title, 19.0);
    let pad = (caption_h / 2).min(5);
    let (w, _) = area.dim_in_pixel();
    super::text::draw_text(
        area,
        &p.title,
        (w as i32 / 2, pad),
        19.0,
        (HPos::Center, VPos::Top),
        false,
    )
    .map_err(e)?;
    let (_, body) = area.split_vertically(caption_h + 2 * pad);
    let (x_area, y_area) = (44, 34 + 9 * y_label_width);
    let mut chart = ChartBuilder::on(&body)
        .margin(8)
        .margin_right(22)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(
            Ticked {
                lo: xa,
                hi: xb,
                major: xt.major.clone(),
                minor: xt.minor.clone(),
            },
            Ticked {
                lo: ya,
                hi: yb,
                major: yt.major.clone(),
                minor: yt.minor.clone(),
            },
        )
        .map_err(e)?;
    let (xs, ys) = (p.x, p.y);
    let (xstep, ystep) = (xt.step, yt.step);
    let xf = move |v: &f64| tick_label(&xs, xstep, *v);
    let yf = move |v: &f64| tick_label(&ys, ystep, *v);
    chart
        .configure_mesh()
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .bold_line_style(RGBColor(205, 205, 205))
        .light_line_style(RGBColor(236, 236, 236))
        .draw()
        .map_err(e)?;

    // the axis descriptions where plotters' `x_desc` / `y_desc` put them, with subscripts
    let (base_x, base_y) = area.get_base_pixel();
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (px, py) = (
        (px.start - base_x)..(px.end - base_x),
        (py.start - base_y)..(py.end - base_y),
    );
    super::text::draw_text(
        area,
        &p.x_label,
        ((px.start + px.end) / 2, py.end + x_area),
        15.0,
        (HPos::Center, VPos::Bottom),
        false,
    )
    .map_err(e)?;
    super::text::draw_text(
        area,
        &p.y_label,
        (px.start - y_area as i32, (py.start + py.end) / 2),
        15.0,
        (HPos::Center, VPos::Top),
        true,
    )
    .map_err(e)?;
    let columns = chart.plotting_area().dim_in_pixel().0;
    let mut any_label = false;
    for c in &p.curves {
        let pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .filter_map(|&(x, y)| Some((p.x.map(x)?, p.y.map(y)?)))
            .collect();
        let pts = decimate(&pts, xa, xb, columns);
        let color = RGBColor(c.color.0, c.color.1, c.color.2);
        let style = color.stroke_width(c.width.max(1));
        let dashed = c.dashed;
        let anno = if dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 9, 6, style))
                .map_err(e)?
        } else {
            // One path element per segment: plotters fills a wide polyline as a single
            // polygon, which leaves holes where a dense curve doubles back on itself.
            chart
                .draw_series(
                    pts.windows(2)
                        .map(|w| PathElement::new(vec![w[0], w[1]], style)),
                )
                .map_err(e)?
        };
        if let Some(label) = &c.label {
            any_label = true;
            anno.label(super::text::plain(label)).legend(move |(x, y)| {
                let gap = if dashed { 5 } else { 0 };
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (12 - gap, 0)], style)
                    + PathElement::new(vec![(12 + gap, 0), (26, 0)], style)
            });
        }
    }
    if any_label {
        let pos = match p.legend {
            LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendPosition::UpperRight => SeriesLabelPosition::UpperRight,
            LegendPosition::LowerLeft => SeriesLabelPosition::LowerLeft,
            LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .margin(8)
            .legend_area_size(30)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(120, 120, 120))
            .label_font((FONT, 14))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

impl Figure {
    fn check(&self) -> Result<(), PlotError> {
        let problem = if self.rows == 0 || self.cols == 0 {
            Some(format!("empty grid {} x {}", self.rows, self.cols))
        } else if self.panels.len() > self.rows * self.cols {
            Some(format!(
                "{} panels do not fit a {} x {} grid",
                self.panels.len(),
                self.rows,
                self.cols
            ))
        } else if self.size.0 < 200 || self.size.1 < 150 || self.size.0 > 8000 || self.size.1 > 8000
        {
            Some(format!(
                "size {} x {} outside 200x150 ... 8000x8000",
                self.size.0, self.size.1
            ))
        } else {
            None
        };
        match problem {
            Some(problem) => Err(PlotError::Figure {
                figure: self.title.clone(),
                problem,
            }),
            None => Ok(()),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let fail = |message: String| PlotError::Draw {
            figure: self.title.clone(),
            message,
        };
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| fail(e.to_string());
        root.fill(&WHITE).map_err(e)?;
        // the title as plotters' `titled` places it, drawn with subscripts (`super::text`)
        let (_, title_h) = super::text::text_size(&root, &self.title, 24.0);
        let pad = (title_h / 2).min(5);
        let (w, _) = root.dim_in_pixel();
        super::text::draw_text(
            &root,
            &self.title,
            (w as i32 / 2, pad),
            24.0,
            (HPos::Center, VPos::Top),
            false,
        )
        .map_err(e)?;
        let (_, mut body) = root.split_vertically(title_h + 2 * pad);
        if !self.legend.is_empty() {
            let (legend, rest) = body.split_vertically(34);
            draw_legend_row(&legend, &self.legend).map_err(e)?;
            body = rest;
        }
        let areas = body.split_evenly((self.rows, self.cols));
        for (area, panel) in areas.iter().zip(&self.panels) {
            draw_panel(area, panel).map_err(fail)?;
        }
        root.present().map_err(e)?;
        Ok(())
    }

    /// Renders the figure as a PNG file image (8-bit RGB).
    ///
    /// # Errors
    /// [`PlotError::Figure`] for an inconsistent figure (grid, size, an invalid axis),
    /// [`PlotError::Font`] if the bundled font cannot be registered, [`PlotError::Draw`] /
    /// [`PlotError::Png`] for rendering or encoding failures.
    pub fn render_png(&self) -> Result<Vec<u8>, PlotError> {
        self.check()?;
        super::register_fonts()?;
        let (w, h) = self.size;
        let mut rgb = vec![0u8; w as usize * h as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            self.draw(root)?;
        }
        let png_err = |e: png::EncodingError| PlotError::Png {
            figure: self.title.clone(),
            message: e.to_string(),
        };
        let mut out = Vec::with_capacity(rgb.len() / 8);
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Fast);
            let mut wr = enc.write_header().map_err(png_err)?;
            wr.write_image_data(&rgb).map_err(png_err)?;
            wr.finish().map_err(png_err)?;
        }
        Ok(out)
    }

    /// Renders the figure as SVG text (text as `<text>` elements, font family
    /// `sans-serif`).
    ///
    /// # Errors
    /// As [`Figure::render_png`] (without the PNG encoding).
    pub fn render_svg(&self) -> Result<String, PlotError> {
        self.check()?;
        super::register_fonts()?;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, self.size).into_drawing_area();
            self.draw(root)?;
        }
        Ok(svg)
    }

    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`, each atomically, and returns the
    /// two paths. Both are rendered in memory first, so a rendering error writes nothing.
    ///
    /// # Errors
    /// Rendering errors as [`Figure::render_png`]; [`PlotError::Io`] naming the file.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<[PathBuf; 2], PlotError> {
        let png = self.render_png()?;
        let svg = self.render_svg()?;
        let p = dir.join(format!("{stem}.png"));
        let s = dir.join(format!("{stem}.svg"));
        for (path, bytes) in [(&p, png.as_slice()), (&s, svg.as_bytes())] {
            write_atomic(path, bytes).map_err(|source| PlotError::Io {
                path: path.clone(),
                source,
            })?;
        }
        Ok([p, s])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_and_order() {
        // 10 000 points on 100 columns, one spike per column at a different place
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| {
                let x = i as f64 / 10_000.0;
                let y = if i % 100 == 37 {
                    5.0
                } else if i % 100 == 71 {
                    -3.0
                } else {
                    0.0
                };
                (x, y)
            })
            .collect();
        let d = decimate(&pts, 0.0, 1.0, 100);
        assert!(d.len() <= 400, "{} points", d.len());
        assert_eq!(d.iter().filter(|p| p.1 == 5.0).count(), 100);
        assert_eq!(d.iter().filter(|p| p.1 == -3.0).count(), 100);
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
    }
}
