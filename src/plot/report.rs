//! `report.md` of a run and the summary table shown at the end of `dss-nn run`.
//!
//! The table holds the `summary.csv` values of each controller (same quantities and units:
//! ISE in m² s, RMS in m, NRMS and peak error in % of the numerical-substructure output,
//! synchronization delay in ms, `max |u_f|` in the units of the control `u`, to which `u_f`
//! is added ([`control_unit`]: m for the QM rig's actuator demand and a component plant's
//! servo-valve command, a displacement demand; for a `tf` plant the units of the input of
//! `G0` and `G2`, which the scenario does not name)); an undefined metric is shown as `-`. The report embeds the plots by relative links, so the output
//! directory can be shared as it is.

use std::fmt::Write as _;

use super::figures::NamedFigure;
use crate::model::PlantKind;
use crate::sim::SummaryRow;

/// The units of the control `u` of a plant, and so of `u_f` (added to `u`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControlUnit {
    /// The unit as a column header shows it (`m`, or `units of u`).
    pub unit: &'static str,
    /// What `u` is, for a sentence in the report.
    pub meaning: &'static str,
}

/// The units of `u` (and `u_f`) for `plant`: the QM rig's actuator demand (m: the actuators
/// `G_Ay = 43.6 / (s + 37.6)` turn it into a displacement), a component plant's servo-valve
/// command (m: the servo-hydraulic model's command `u`, times the command gain, is a
/// displacement demand), a `tf` plant's input to `G0` and `G2` (units as declared by the
/// scenario's transfer functions, not named in the file).
pub fn control_unit(plant: PlantKind) -> ControlUnit {
    match plant {
        PlantKind::Qm => ControlUnit {
            unit: "m",
            meaning: "the actuator displacement demand of the QM rig",
        },
        PlantKind::Components => ControlUnit {
            unit: "m",
            meaning: "the servo-valve command, a displacement demand of the transfer system",
        },
        PlantKind::Tf => ControlUnit {
            unit: "units of u",
            meaning: "the input of G0 and G2, in the units their transfer functions take",
        },
    }
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or_else(|| "-".to_string(), f)
}

/// Header and cells of the summary table; `full` adds RMS, delay and the final ‖W‖.
fn table(rows: &[SummaryRow], full: bool, u: ControlUnit) -> (Vec<String>, Vec<Vec<String>>) {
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
    h.push(format!("max |u_f| ({})", u.unit));
    if full {
        h.push("final ‖W‖".into());
    }
    // the vRTHS criteria where the scenario has a reference structure
    let criteria = rows.iter().any(|r| r.criteria.is_some());
    if criteria {
        h.push("J1 (ms)".into());
        h.extend((2..=9).map(|j| format!("J{j} (%)")));
    }
    h.push("status".into());
    let cells = rows
        .iter()
        .map(|r| {
            let mut c = vec![r.controller.clone()];
            if !r.completed() {
                // a partial run's metrics are not the test's: empty cells, the status says why
                c.extend(std::iter::repeat_n("-".to_string(), h.len() - 2));
                c.push(r.status.clone());
                return c;
            }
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
            if criteria {
                let j = r.criteria.unwrap_or([None; 9]);
                c.push(opt(j[0], |v| format!("{v:.1}")));
                c.extend(j[1..].iter().map(|&v| opt(v, |v| format!("{v:.2}"))));
            }
            c.push(r.status.clone());
            c
        })
        .collect();
    (h, cells)
}

/// The vRTHS benchmark's criteria, one line each (`data/vrths/README.md`): `x_m` the
/// measured displacement, `y_n1..` the numerical substructure's floors, `x_r1..` the
/// reference structure's, `σ` the standard deviation.
const CRITERIA_DEFINITIONS: &str = "\nThe vRTHS benchmark's criteria (x_m the measured \
displacement, y_n the numerical substructure's floors, x_r the reference structure's, σ the \
standard deviation):\n\n\
- J1: the delay of x_m behind y_n1 at the correlation peak (ms);\n\
- J2: 100 σ(x_m - y_n1) / σ(y_n1), the tracking error (%);\n\
- J3: 100 max|x_m - y_n1| / max|y_n1|, its peak (%);\n\
- J4: 100 σ(x_m - x_r1) / σ(x_r1), floor 1 against the reference (%);\n\
- J5: 100 max|x_m - x_r1| / max|x_r1|, its peak (%);\n\
- J6, J7: the J4 measure of floors 2 and 3 (%);\n\
- J8, J9: the J5 measure of floors 2 and 3 (%).\n";

/// The fixed-width summary table printed by `dss-nn run` (one line per controller):
/// ISE per channel and total, NRMS and peak error per channel, `max |u_f|` (in `u`'s units),
/// J1-J9 where the scenario has a reference structure, and status.
pub fn summary_text(rows: &[SummaryRow], u: ControlUnit) -> String {
    let (h, cells) = table(rows, false, u);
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

/// The summary table as Markdown (all `summary.csv` quantities; `max |u_f|` in `u`'s units).
pub fn summary_markdown(rows: &[SummaryRow], u: ControlUnit) -> String {
    let (h, cells) = table(rows, true, u);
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

/// What a report is about: the scenario's name and description, the test (`test`: its first
/// line, the excitation, is the section heading, the others (plant, rig, sampling,
/// controllers) a list; from the scenario's values, see
/// [`crate::scenario::describe::test_lines`]) and the units of the control `u`.
#[derive(Debug, Clone, Copy)]
pub struct ReportHead<'a> {
    /// Scenario name.
    pub name: &'a str,
    /// Scenario description.
    pub description: &'a str,
    /// The test's lines.
    pub test: &'a [String],
    /// The units of `u` and `u_f` ([`control_unit`]).
    pub control: ControlUnit,
}

/// The text of `report.md`: the [`ReportHead`], the summary table,
/// the figures (`<stem>.png` embedded, `<stem>.svg` linked; paths relative to the report),
/// the list of data files, and `notes` (e.g. why a figure is absent).
pub fn run_report(
    head: &ReportHead<'_>,
    rows: &[SummaryRow],
    figures: &[NamedFigure],
    data_files: &[String],
    notes: &[String],
) -> String {
    let ReportHead {
        name,
        description,
        test,
        control,
    } = *head;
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
    out.push_str(&summary_markdown(rows, control));
    out.push_str(
        "\nISE = ∫ y_i² dt; NRMS and peak: RMS and peak of y_i in % of those of the numerical \
         output z1_i; delay: lag of z2_i behind z1_i at the cross-correlation peak.",
    );
    let _ = writeln!(
        out,
        " u_f is added to the control u, so it has u's units ({}): {}.",
        control.unit, control.meaning
    );
    if rows.iter().any(|r| r.criteria.is_some()) {
        out.push_str(CRITERIA_DEFINITIONS);
    }
    if !figures.is_empty() {
        let _ = writeln!(out, "\n## Plots\n");
        for f in figures {
            let title = super::text::plain(&f.figure.title);
            let _ = writeln!(out, "### {title}\n");
            let _ = writeln!(out, "{}\n", f.caption);
            let _ = writeln!(
                out,
                "![{}]({}.png)\n\n[SVG]({}.svg)\n",
                title.replace(['[', ']'], ""),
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
