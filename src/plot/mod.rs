//! Plots of a DSS test and of a design, after the paper's Figs. 6-11, and the run report.
//!
//! - `chart`: a figure description (grid of panels of curves) rendered to PNG and SVG
//!   with plotters, decimated per pixel column, written atomically.
//! - `figures`: the DSS figures: DSS errors per controller (Figs. 7, 8), NN compensation
//!   signals (Figs. 9, 10), running ISE (Fig. 11), error amplitude against the chirp's
//!   instantaneous frequency (the low/high-frequency claim of Sec. IV-B), and the Bode
//!   plots of `K_y`, `K_d` (Fig. 6).
//! - `views`: per controller the synchronization (`z2` against `z1`), the excitation `d`
//!   and the error spectrum (Welch PSD of `y`), for any signal.
//! - `sweep`: the ISE distribution of a sweep (empirical CDF per controller).
//! - `report`: `report.md`, the summary table and the plots of a run as one document.
//! - `compare`: several run folders side by side (`dss-nn compare`): their summaries with
//!   ratios; `compare_figures`: the overlays of their DSS errors and running ISE.
//! - `adaptation`: an adaptive row's learned parameters over the run (`adaptation-<id>`: the
//!   NN weight norm and leading weights, the guard's fade factor; the ATS coefficients).
//! - `ticks` (private): the axis ticks and labels of `chart`.
//! - `text`: subscripts in figure text (`_{...}`: Unicode where the bundled font has the
//!   glyph, else a smaller, lowered run), [`plain`] for text drawn without them.
//!
//! Text is drawn with DejaVu Sans, bundled in the crate (`assets/fonts/DejaVuSans.ttf`,
//! Bitstream Vera licence in `assets/fonts/LICENSE-DejaVu.txt`) and registered with
//! plotters' `register_font` on first use, so rendering needs no system font or fontconfig.

mod adaptation;
mod chart;
mod compare;
mod compare_figures;
mod figures;
mod report;
mod structure;
mod sweep;
mod text;
mod ticks;
mod views;

pub use adaptation::{LEADING, adaptation_figure, adaptation_figures, leading_parameters};
pub use compare::{
    COMPARE_ROWS, CompareError, CompareRow, RunDir, Series, SummaryLine, compare_csv,
    compare_markdown, compare_rows, compare_text, read_run, read_runs,
};
pub use compare_figures::compare_figures;
pub use figures::{
    ISE_LOG_DECADES_BELOW, NamedFigure, bode_figure, compensation_figure, controller_legend,
    controller_style, controller_title, dss_error_figure, error_vs_frequency_figure, ise_figure,
    ise_log_axis, run_figures, sliding_rms, unwrap_degrees,
};
pub use report::{
    ControlUnit, ReportHead, control_unit, run_report, summary_markdown, summary_text,
};
pub use structure::{
    STRONG_MOTION_FRACTION, floor_figure, strong_motion_window, structure_figures, tracking_figure,
};
pub use sweep::ise_cdf_figure;
pub use text::{SUB_DROP, SUB_SCALE, plain};
pub use views::{
    MAX_PATH_POINTS, error_spectrum_figure, excitation_figure, spectrum_note, sync_figure,
    thinned_path, view_figures,
};

use std::path::PathBuf;
use std::sync::OnceLock;

pub use chart::{Axis, Curve, Figure, LegendEntry, LegendPosition, Panel};

/// The font family name the plots use (registered by [`register_fonts`]).
pub const FONT: &str = "sans-serif";

/// The bundled TTF (DejaVu Sans 2.37).
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// A figure could not be built, rendered or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The bundled font was rejected by the font loader.
    #[error("registering the bundled font DejaVu Sans failed")]
    Font,
    /// The figure description is inconsistent.
    #[error("figure '{figure}': {problem}")]
    Figure {
        /// Figure title.
        figure: String,
        /// What is wrong.
        problem: String,
    },
    /// plotters failed while drawing.
    #[error("drawing figure '{figure}': {message}")]
    Draw {
        /// Figure title.
        figure: String,
        /// The backend's message.
        message: String,
    },
    /// PNG encoding failed.
    #[error("encoding figure '{figure}' as PNG: {message}")]
    Png {
        /// Figure title.
        figure: String,
        /// The encoder's message.
        message: String,
    },
    /// Writing a file failed (the cause is the error's source).
    #[error("writing {}", path.display())]
    Io {
        /// The target file.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

/// Registers the bundled DejaVu Sans as [`FONT`] (all styles fall back to it). Idempotent
/// and thread safe; [`Figure::render_png`] and [`Figure::render_svg`] call it.
///
/// # Errors
/// [`PlotError::Font`] if the font data cannot be parsed (it is checked by a test).
pub fn register_fonts() -> Result<(), PlotError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font(FONT, plotters::style::FontStyle::Normal, DEJAVU_SANS)
            .is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}
