//! Progress on stderr: bars drawn only when stderr is a terminal and `--quiet` is not given,
//! and the observer that drives a bar from a simulation (and stops it on Ctrl-C).

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use dss_nn::sim::RunObserver;

/// Whether progress bars are drawn: not `--quiet` and stderr is a terminal.
pub fn show_progress(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// A progress bar (or a hidden one) with the style of this binary: `prefix`, the bar, the
/// count of `unit`, the elapsed time and the estimate of what is left.
pub fn progress_bar(visible: bool, prefix: &str, unit: &str) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    let template = format!(
        "{{prefix:>20}} [{{bar:36.cyan/blue}}] {{pos:>6}}/{{len}} {unit} {{elapsed_precise}} eta {{eta}}"
    );
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(prefix.to_string());
    bar
}

/// The bar of a sweep: `len` samples, no prefix.
pub fn samples_bar(len: u64, quiet: bool) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if !show_progress(quiet) {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} samples  {elapsed_precise} (eta {eta})")
    {
        pb.set_style(style);
    }
    pb
}

/// Drives a progress bar from [`RunObserver::progress`]; stops the run on Ctrl-C.
pub struct BarObserver(pub ProgressBar);

impl RunObserver for BarObserver {
    fn progress(&mut self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
    fn should_stop(&self) -> bool {
        super::interrupt::requested()
    }
}
