//! `report.md` of a run and the summary table shown at the end of `dss-nn run`.
//!
//! The table holds the `summary.csv` values of each controller (same quantities and units:
//! ISE in m² s, RMS in m, NRMS and peak error in % of the numerical-substructure output,
//! synchronization delay in ms, `max |u_f|` in actuator-demand units (m)); an undefined
//! metric is shown as `-`. The report embeds the plots by relative links, so the output
//! directory can be shared as it is.

use std::fmt::Write as _;

use super::figures::NamedFigure;
use crate::sim::summary::SummaryRow;

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or_else(|| "-".to_string(), f)
}

/// Header and cells of the summary table; `full` adds RMS, delay and the final ‖W‖.
fn table(rows: &[SummaryRow], full: bool) -> (Vec<String>, Vec<Vec<String>>) {
    let ny = rows.iter().map(|r| r.ise.len()).max().unwrap_or(0);
    let mut h = vec!["controller".to_string()];
    for i in 1..=ny {
        h.push(format!("ISE y{i} (m² s)"));
    }
    h.push("ISE total (m² s)".into());
    if full {
        for i in 1..=ny {
            h.push(format!("RMS y{i} (m)"));
        }
    }
    for i in 1..=ny {
        h.push(format!("NRMS y{i} (%)"));
    }
    for i in 1..=ny {
        h.push(format!("peak y{i} (%)"));
    }
    if full {
        for i in 1..=ny {
            h.push(format!("delay y{i} (ms)"));
        }
    }
    h.push("max |u_f|".into());
    if full {
        h.push("final ‖W‖".into());
    }
    h.push("status".into());
    let cells = rows
        .iter()
        .map(|r| {
            let mut c = vec![r.controller.clone()];
            let get = |v: &Vec<f64>, i: usize| v.get(i).copied();
            let getn = |v: &Vec<Option<f64>>, i: usize| v.get(i).copied().flatten();
            for i in 0..ny {
                c.push(opt(get(&r.ise, i), |v| format!("{v:.4e}")));
            }
            c.push(format!("{:.4e}", r.ise_total));
            if full {
                for i in 0..ny {
                    c.push(opt(get(&r.rms, i), |v| format!("{v:.3e}")));
                }
            }
            for i in 0..ny {
                c.push(opt(getn(&r.nrms_percent, i), |v| format!("{v:.2}")));
            }
            for i in 0..ny {
                c.push(opt(getn(&r.peak_percent, i), |v| format!("{v:.2}")));
            }
            if full {
                for i in 0..ny {
                    c.push(opt(getn(&r.delay_s, i), |v| format!("{:.2}", 1e3 * v)));
                }
            }
            c.push(format!("{:.3e}", r.max_abs_uf));
            if full {
                c.push(format!("{:.3e}", r.weight_norm));
            }
            c.push(r.status.clone());
            c
        })
        .collect();
    (h, cells)
}

/// The fixed-width summary table printed by `dss-nn run` (one line per controller):
/// ISE per channel and total, NRMS and peak error per channel, `max |u_f|` and status.
pub fn summary_text(rows: &[SummaryRow]) -> String {
    let (h, cells) = table(rows, false);
    let ncol = h.len();
    let mut width: Vec<usize> = h.iter().map(|s| s.chars().count()).collect();
    for row in &cells {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut out = String::new();
    for line in std::iter::once(&h).chain(&cells) {
        for (k, c) in line.iter().enumerate() {
            let pad = width[k].saturating_sub(c.chars().count());
            if k == 0 {
                let _ = write!(out, "{c}{}", " ".repeat(pad));
            } else if k == ncol - 1 {
                let _ = write!(out, "  {c}");
            } else {
                let _ = write!(out, "  {}{c}", " ".repeat(pad));
            }
        }
        out.push('\n');
    }
    out
}

/// The summary table as Markdown (all `summary.csv` quantities).
pub fn summary_markdown(rows: &[SummaryRow]) -> String {
    let (h, cells) = table(rows, true);
    let esc = |s: &str| s.replace('|', "\\|");
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| {} |",
        h.iter().map(|s| esc(s)).collect::<Vec<_>>().join(" | ")
    );
    let _ = writeln!(
        out,
        "|{}",
        h.iter()
            .enumerate()
            .map(|(k, _)| if k == 0 || k == h.len() - 1 {
                "---|"
            } else {
                "---:|"
            })
            .collect::<String>()
    );
    for row in &cells {
        let _ = writeln!(
            out,
            "| {} |",
            row.iter().map(|s| esc(s)).collect::<Vec<_>>().join(" | ")
        );
    }
    out
}

/// The text of `report.md`: scenario name and description, the test (`test`: its first
/// line, the excitation, is the section heading, the others (plant, rig, sampling,
/// controllers) a list; from the scenario's values, see
/// [`crate::scenario::describe::test_lines`]), the summary table,
/// the figures (`<stem>.png` embedded, `<stem>.svg` linked; paths relative to the report),
/// the list of data files, and `notes` (e.g. why a figure is absent).
pub fn run_report(
    name: &str,
    description: &str,
    test: &[String],
    rows: &[SummaryRow],
    figures: &[NamedFigure],
    data_files: &[String],
    notes: &[String],
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# DSS test `{name}`\n");
    if !description.trim().is_empty() {
        let _ = writeln!(out, "{}\n", description.trim());
    }
    if let Some((first, rest)) = test.split_first() {
        let _ = writeln!(out, "## Test: {first}\n");
        for l in rest {
            let _ = writeln!(out, "- {l}");
        }
        out.push('\n');
    }
    let _ = writeln!(out, "## Summary\n");
    out.push_str(&summary_markdown(rows));
    out.push_str(
        "\nISE = ∫ y_i² dt; NRMS and peak: RMS and peak of y_i in % of those of the numerical \
         output z1_i; delay: lag of z2_i behind z1_i at the cross-correlation peak.\n",
    );
    if !figures.is_empty() {
        let _ = writeln!(out, "\n## Plots\n");
        for f in figures {
            let _ = writeln!(out, "### {}\n", f.figure.title);
            let _ = writeln!(out, "{}\n", f.caption);
            let _ = writeln!(
                out,
                "![{}]({}.png)\n\n[SVG]({}.svg)\n",
                f.figure.title.replace(['[', ']'], ""),
                f.stem,
                f.stem
            );
        }
    }
    if !notes.is_empty() {
        let _ = writeln!(out, "## Notes\n");
        for n in notes {
            let _ = writeln!(out, "- {n}");
        }
        out.push('\n');
    }
    if !data_files.is_empty() {
        let _ = writeln!(out, "## Data files\n");
        for d in data_files {
            let _ = writeln!(out, "- [{d}]({d})");
        }
    }
    out
}
