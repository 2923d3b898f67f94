//! The output schema of a run, defined here once: the per-controller summary (one row of
//! `summary.csv`, [`SummaryRow`], whose metric columns a sweep repeats in `sweep.csv`) and the
//! columns of `timeseries-<controller>.csv` ([`timeseries_columns`]); every writer and reader
//! uses them.
//!
//! The time-series columns, in file order: `t` (s), `d1..` (the excitation, in its
//! quantity's units), `z1_1..`, `z2_1..`, `y1..` (m, `y = z1 - z2`), `u1..` (the control),
//! `uf1..` (the compensator's part of it, as applied), `uf_active` (the guard's fade
//! factor of it, 0..1; 1 for a row without a guard), `ise_y1..` (the running ISE, m² s), and for a
//! component plant `yn_<k>..` (the numerical substructure's other floors), `xr_1..` (the
//! reference structure), `f_m1..` (the measured interface force as the numerical
//! substructure receives it, N: the load-cell reading `force_delay_samples` earlier, sensor
//! noise and converter included, zero before the first reading) and `u_da1..` (the command
//! after the transfer system's D/A converter, saturation at `±command_span` then the
//! quantizer: what the servo-hydraulic truth holds over the next interval; the `ideal` row,
//! which has no converter, repeats `u`).
//!
//! The metric columns for `n` DSS outputs `y = z1 - z2` (eq. 1), in file order:
//! `ise_y1..ise_yn` (m^2 s), `ise_total` (their sum), `rms_y1..` (m), `nrms_percent_y1..`
//! (% of the RMS of `z1`), `peak_percent_y1..` (% of the peak of `z1`), `delay_s_y1..` (s,
//! `z2` behind `z1`), `max_abs_uf` (largest `|u_f|`, in the units of the control `u` it is added
//! to: m of actuator demand for the QM rig and a component plant's servo command, the input
//! units of `G0`, `G2` for a `tf` plant), `weight_norm` (final `‖W‖_F`),
//! `min_eig_l` (smallest eigenvalue of the filtered regressor matrix `L`, Remark 4),
//! `fallbacks` (the guard's count of fallbacks, `[nn.guard]`; 0 for an unguarded adaptive row,
//! empty for a row without adaptation): `5 n + 5` columns; a scenario with a reference structure (a component plant's structural model)
//! appends the vRTHS benchmark's criteria [`CRITERIA_COLUMNS`] `j1_ms,j2,...,j9`
//! ([`crate::sim::criteria`]): `5 n + 14` columns. An undefined metric (zero reference, no
//! correlation peak, no `L`) is an empty field. `METRIC_COLUMNS` here is the only statement of this layout: the `summary.csv`
//! writer ([`crate::sim::files::summary_csv`]), the sweep table and its reader use it.

/// The header of `timeseries-*.csv` for `nd` excitations, `ny` errors, `nu` controls,
/// `n_others` other floors, `n_reference` reference outputs, `n_force` fed-back interface
/// forces and `n_command` D/A commands (the last two: a component plant's `ny` and `nu`,
/// 0 for the other plants).
pub fn timeseries_columns(
    (nd, ny, nu): (usize, usize, usize),
    n_others: usize,
    n_reference: usize,
    (n_force, n_command): (usize, usize),
) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    let mut group = |n: usize, name: &dyn Fn(usize) -> String| h.extend((1..=n).map(name));
    group(nd, &|i| format!("d{i}"));
    group(ny, &|i| format!("z1_{i}"));
    group(ny, &|i| format!("z2_{i}"));
    group(ny, &|i| format!("y{i}"));
    group(nu, &|i| format!("u{i}"));
    group(nu, &|i| format!("uf{i}"));
    group(1, &|_| "uf_active".into());
    group(ny, &|i| format!("ise_y{i}"));
    // a structure's other floors y_n2.. (z1 is y_n1) and the reference structure's x_r1..
    group(n_others, &|i| format!("yn_{}", ny + i));
    group(n_reference, &|i| format!("xr_{i}"));
    // a component plant's fed-back interface force and D/A command
    group(n_force, &|i| format!("f_m{i}"));
    group(n_command, &|i| format!("u_da{i}"));
    h
}

/// Per-controller summary numbers (one `summary.csv` row).
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// Controller id.
    pub controller: String,
    /// `ok` or `diverged at t = ...`.
    pub status: String,
    /// Time of the last completed sample (s) of a run that stopped early; `None` for a
    /// completed run. A diverged row's metrics are not those of the test: every file and
    /// table leaves them empty ([`SummaryRow::metrics`]), the fields below keep them for a
    /// caller that wants to see how far it got.
    pub diverged_at_s: Option<f64>,
    /// ISE per channel (m^2 s).
    pub ise: Vec<f64>,
    /// Sum of the channel ISEs.
    pub ise_total: f64,
    /// RMS error per channel (m).
    pub rms: Vec<f64>,
    /// RMS error as % of the RMS of z1, per channel (None when z1 is zero).
    pub nrms_percent: Vec<Option<f64>>,
    /// Peak error as % of the peak of z1, per channel (None when z1 is zero).
    pub peak_percent: Vec<Option<f64>>,
    /// Synchronization delay of z2 behind z1 from the cross-correlation peak (s), None when
    /// it cannot be located.
    pub delay_s: Vec<Option<f64>>,
    /// Largest |u_f| (0 for `lqr`).
    pub max_abs_uf: f64,
    /// Final ‖W‖_F (0 for `lqr`).
    pub weight_norm: f64,
    /// Smallest eigenvalue of the filtered regressor matrix `L` at the end (the persistent
    /// excitation monitor of Remark 4; None for `lqr` and law (18), which have no `L`).
    pub min_eig_l: Option<f64>,
    /// The guard's fallbacks (entries into "adaptation hurts", `[nn.guard]`): 0 for an
    /// unguarded adaptive row, `None` (an empty field) for a row without adaptation.
    pub fallbacks: Option<u64>,
    /// The benchmark's criteria J1 (ms), J2-J9 (%) when the scenario has a reference
    /// structure (J6-J9 need three floors; all `None` when the run stopped early or a
    /// criterion is undefined), `None` without one: the columns follow the scenario, not the
    /// outcome.
    pub criteria: Option<[Option<f64>; 9]>,
}

/// The criteria columns of a run with a reference structure, in file order.
pub const CRITERIA_COLUMNS: [&str; 9] = ["j1_ms", "j2", "j3", "j4", "j5", "j6", "j7", "j8", "j9"];

/// One metric of a [`SummaryRow`]: a column, or a column per output channel.
struct MetricColumn {
    /// Column name; a per-channel metric appends the 1-based channel number.
    name: &'static str,
    /// One column per output channel.
    per_channel: bool,
    /// The value of channel `i` (ignored for a scalar metric); `None` is an empty field.
    value: fn(&SummaryRow, usize) -> Option<f64>,
}

/// The metrics in file order (see the module documentation).
const METRIC_COLUMNS: &[MetricColumn] = &[
    MetricColumn {
        name: "ise_y",
        per_channel: true,
        value: |r, i| r.ise.get(i).copied(),
    },
    MetricColumn {
        name: "ise_total",
        per_channel: false,
        value: |r, _| Some(r.ise_total),
    },
    MetricColumn {
        name: "rms_y",
        per_channel: true,
        value: |r, i| r.rms.get(i).copied(),
    },
    MetricColumn {
        name: "nrms_percent_y",
        per_channel: true,
        value: |r, i| r.nrms_percent.get(i).copied().flatten(),
    },
    MetricColumn {
        name: "peak_percent_y",
        per_channel: true,
        value: |r, i| r.peak_percent.get(i).copied().flatten(),
    },
    MetricColumn {
        name: "delay_s_y",
        per_channel: true,
        value: |r, i| r.delay_s.get(i).copied().flatten(),
    },
    MetricColumn {
        name: "max_abs_uf",
        per_channel: false,
        value: |r, _| Some(r.max_abs_uf),
    },
    MetricColumn {
        name: "weight_norm",
        per_channel: false,
        value: |r, _| Some(r.weight_norm),
    },
    MetricColumn {
        name: "min_eig_l",
        per_channel: false,
        value: |r, _| r.min_eig_l,
    },
    MetricColumn {
        name: "fallbacks",
        per_channel: false,
        value: |r, _| r.fallbacks.map(|n| n as f64),
    },
];

/// Calls `f(metric, channel)` for every metric column for `n_outputs` channels, in file
/// order (`channel` is 0-based and 0 for a scalar metric).
fn for_each_column(n_outputs: usize, mut f: impl FnMut(&MetricColumn, Option<usize>)) {
    for m in METRIC_COLUMNS {
        if m.per_channel {
            for i in 0..n_outputs {
                f(m, Some(i));
            }
        } else {
            f(m, None);
        }
    }
}

impl SummaryRow {
    /// The metric column names for `n_outputs` DSS outputs, in file order, with the
    /// criteria columns when `criteria`.
    pub fn metric_columns(n_outputs: usize, criteria: bool) -> Vec<String> {
        let mut v = Vec::new();
        for_each_column(n_outputs, |m, ch| {
            v.push(match ch {
                Some(i) => format!("{}{}", m.name, i + 1),
                None => m.name.to_string(),
            });
        });
        if criteria {
            v.extend(CRITERIA_COLUMNS.iter().map(|c| c.to_string()));
        }
        v
    }

    /// The number of outputs `n` of `count` metric columns and whether they end with the
    /// criteria columns: `None` unless `count` is `5 n + 5` or `5 n + 14` for some `n`
    /// (per-channel metrics times `n` plus the scalar ones; the two forms never coincide).
    pub fn n_outputs_of(count: usize) -> Option<(usize, bool)> {
        let per = METRIC_COLUMNS.iter().filter(|m| m.per_channel).count();
        let scalars = METRIC_COLUMNS.len() - per;
        let of = |c: usize| {
            (c >= scalars && (c - scalars).is_multiple_of(per)).then(|| (c - scalars) / per)
        };
        of(count).map(|n| (n, false)).or_else(|| {
            count
                .checked_sub(CRITERIA_COLUMNS.len())
                .and_then(of)
                .map(|n| (n, true))
        })
    }

    /// Whether the row has the criteria columns.
    pub fn has_criteria(&self) -> bool {
        self.criteria.is_some()
    }

    /// The number of DSS outputs of this row.
    pub fn n_outputs(&self) -> usize {
        self.ise.len()
    }

    /// Whether the run completed (its metrics are those of the whole test).
    pub fn completed(&self) -> bool {
        self.diverged_at_s.is_none()
    }

    /// The metrics in [`SummaryRow::metric_columns`] order (`None`: an empty field). All
    /// `None` for a run that stopped early: the metrics of a partial run (an ISE over 5 ms)
    /// would rank it best.
    pub fn metrics(&self) -> Vec<Option<f64>> {
        let mut v = Vec::new();
        for_each_column(self.n_outputs(), |m, ch| {
            v.push((m.value)(self, ch.unwrap_or(0)))
        });
        if let Some(c) = &self.criteria {
            v.extend_from_slice(c);
        }
        if !self.completed() {
            v.iter_mut().for_each(|x| *x = None);
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_columns_are_those_of_summary_csv() {
        assert_eq!(
            SummaryRow::metric_columns(2, false).join(","),
            "ise_y1,ise_y2,ise_total,rms_y1,rms_y2,nrms_percent_y1,nrms_percent_y2,\
             peak_percent_y1,peak_percent_y2,delay_s_y1,delay_s_y2,max_abs_uf,weight_norm,\
             min_eig_l,fallbacks"
        );
        for n in 0..4 {
            let count = SummaryRow::metric_columns(n, false).len();
            assert_eq!(count, 5 * n + 5);
            assert_eq!(SummaryRow::n_outputs_of(count), Some((n, false)));
            let count = SummaryRow::metric_columns(n, true).len();
            assert_eq!(count, 5 * n + 14);
            assert_eq!(SummaryRow::n_outputs_of(count), Some((n, true)));
        }
        assert!(
            SummaryRow::metric_columns(1, true)
                .join(",")
                .ends_with("min_eig_l,fallbacks,j1_ms,j2,j3,j4,j5,j6,j7,j8,j9")
        );
        assert_eq!(SummaryRow::n_outputs_of(4), None);
        assert_eq!(SummaryRow::n_outputs_of(13), None);
    }

    #[test]
    fn metrics_follow_the_columns() {
        let r = SummaryRow {
            controller: "lqr".into(),
            status: "ok".into(),
            diverged_at_s: None,
            ise: vec![1.0, 2.0],
            ise_total: 3.0,
            rms: vec![4.0, 5.0],
            nrms_percent: vec![Some(6.0), None],
            peak_percent: vec![None, Some(7.0)],
            delay_s: vec![Some(8.0), Some(9.0)],
            max_abs_uf: 10.0,
            weight_norm: 11.0,
            min_eig_l: None,
            fallbacks: Some(2),
            criteria: None,
        };
        let s = Some;
        assert_eq!(
            r.metrics(),
            [
                s(1.0),
                s(2.0),
                s(3.0),
                s(4.0),
                s(5.0),
                s(6.0),
                None,
                None,
                s(7.0),
                s(8.0),
                s(9.0),
                s(10.0),
                s(11.0),
                None,
                s(2.0)
            ]
        );
        let diverged = SummaryRow {
            diverged_at_s: Some(0.005),
            criteria: Some([Some(1.0); 9]),
            ..r
        };
        assert_eq!(diverged.metrics(), vec![None; 15 + 9]);
    }
}
