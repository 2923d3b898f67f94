//! The history of a run's learned parameters: the weights `W` of an NN compensator
//! (`lqr-nn-emod`, `lqr-nn-param-error`, `lqr-nn-composite`, `lqr-nn-inverse`) or the
//! coefficients `a0, a1, a2` of the ATS row, recorded while the run runs
//! ([`AdaptationRecorder`], an observer of the sample loop) into an [`AdaptationHistory`].
//!
//! # What a row holds
//! The row of sample `k` (`t_k = k ts`) holds the parameters that made the sample's control,
//! read before the step adapted them ([`Sample::parameters`]): `W_k` with
//! `u_f[k] = W_k^T Phi_k` (16), so the first row is the initial weights (zero in a run) and
//! the ATS row's initial coefficients (`ats.initial`). An NN row also holds `‖W_k‖_F` and the
//! guard's fade factor `uf_active` of `u_f[k]` (1 without a guard).
//!
//! # Decimation
//! At most [`ADAPTATION_ROWS`] rows on a regular grid plus the last sample: a run of
//! `N + 1` samples keeps every `s`-th sample, `s = ceil((N + 1) / ADAPTATION_ROWS)`
//! ([`AdaptationHistory::stride`]; 1 for a run of at most that many samples), from `k = 0`,
//! and the last sample the run kept when it is not on that grid (so the last row is always
//! the end of the run). The rows are samples, not averages: the parameters change slowly
//! against the sample period, and a row can be compared with a controller stepped
//! to the same sample, bit for bit.
//!
//! # Memory
//! Everything is allocated when the recorder is made (`(rows + 1) (P + 3)` values for `P`
//! parameters); [`RunObserver::sample`] copies at most `P + 3` values and allocates
//! nothing, so the controller's loop stays allocation-free.

use super::executor::{RunObserver, Sample};

/// The largest number of grid rows of an [`AdaptationHistory`] (module docs).
pub const ADAPTATION_ROWS: usize = 2000;

/// Which parameters a history holds, and so its column names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdaptedParameters {
    /// The weights `W` (`n_basis x n_outputs`) of an NN compensator, as `vec(W)`: columns
    /// `w<i>_<j>` (basis function `i`, output `j`, 1-based), `j` the slower index.
    Weights {
        /// `N`, the basis functions.
        n_basis: usize,
        /// `nu`, the compensated outputs.
        n_outputs: usize,
    },
    /// The ATS coefficients of each channel: columns `a0_<c>, a1_<c>, a2_<c>` (1, s, s²;
    /// channel `c` 1-based, the slower index).
    AtsCoefficients {
        /// Channels.
        channels: usize,
    },
}

impl AdaptedParameters {
    /// Number of parameters `P`.
    pub fn len(&self) -> usize {
        match *self {
            Self::Weights { n_basis, n_outputs } => n_basis * n_outputs,
            Self::AtsCoefficients { channels } => 3 * channels,
        }
    }
    /// True when there is nothing to record.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// True for NN weights (with the norm and `uf_active` columns).
    pub fn is_weights(&self) -> bool {
        matches!(self, Self::Weights { .. })
    }
    /// The parameters' column names, in the order of [`Sample::parameters`].
    pub fn names(&self) -> Vec<String> {
        match *self {
            Self::Weights { n_basis, n_outputs } => (0..n_outputs)
                .flat_map(|j| (0..n_basis).map(move |i| format!("w{}_{}", i + 1, j + 1)))
                .collect(),
            Self::AtsCoefficients { channels } => (0..channels)
                .flat_map(|c| (0..3).map(move |a| format!("a{a}_{}", c + 1)))
                .collect(),
        }
    }
    /// The columns of `adaptation-<controller>.csv`: `t`, for weights `weight_norm` and
    /// `uf_active`, then [`names`](Self::names).
    pub fn csv_columns(&self) -> Vec<String> {
        let mut h = vec!["t".to_string()];
        if self.is_weights() {
            h.push("weight_norm".into());
            h.push("uf_active".into());
        }
        h.extend(self.names());
        h
    }
}

/// The recorded parameters of one run (module docs), one vector per column.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptationHistory {
    /// What the parameters are.
    pub kind: AdaptedParameters,
    /// Samples between two grid rows.
    pub stride: usize,
    /// Sample times `t_k` of the rows (s).
    pub t: Vec<f64>,
    /// `‖W_k‖_F = sqrt(Σ w²)` (nalgebra's `norm` of `vec(W_k)`); empty for ATS.
    pub weight_norm: Vec<f64>,
    /// The guard's fade factor of `u_f[k]` (0..1; 1 without a guard); empty for ATS.
    pub uf_active: Vec<f64>,
    /// One vector per parameter, in the order of [`AdaptedParameters::names`].
    pub values: Vec<Vec<f64>>,
}

impl AdaptationHistory {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// The parameters of row `r` (allocates; for tests and readers).
    pub fn row(&self, r: usize) -> Vec<f64> {
        self.values.iter().map(|c| c[r]).collect()
    }
}

/// The grid spacing of a run of `n_samples + 1` samples (module docs).
pub fn adaptation_stride(n_samples: usize) -> usize {
    (n_samples + 1).div_ceil(ADAPTATION_ROWS).max(1)
}

/// The observer that fills an [`AdaptationHistory`] (module docs); every buffer is
/// allocated by [`new`](Self::new).
#[derive(Debug, Clone)]
pub struct AdaptationRecorder {
    history: AdaptationHistory,
    /// The last sample off the grid: `t`, `uf_active`, then the parameters.
    last: Vec<f64>,
    pending: bool,
}

impl AdaptationRecorder {
    /// A recorder of `kind` for a run of samples `k = 0..=n_samples`.
    pub fn new(kind: AdaptedParameters, n_samples: usize) -> Self {
        let stride = adaptation_stride(n_samples);
        let cap = (n_samples + 1).div_ceil(stride) + 1;
        let col = |on: bool| Vec::with_capacity(if on { cap } else { 0 });
        let w = kind.is_weights();
        Self {
            history: AdaptationHistory {
                kind,
                stride,
                t: col(true),
                weight_norm: col(w),
                uf_active: col(w),
                values: (0..kind.len()).map(|_| col(true)).collect(),
            },
            last: vec![0.0; kind.len() + 2],
            pending: false,
        }
    }

    fn push(&mut self, t: f64, uf_active: f64, p: &[f64]) {
        let h = &mut self.history;
        h.t.push(t);
        if h.kind.is_weights() {
            h.weight_norm
                .push(nalgebra::DVectorView::from_slice(p, p.len()).norm());
            h.uf_active.push(uf_active);
        }
        for (c, &v) in h.values.iter_mut().zip(p) {
            c.push(v);
        }
    }

    /// The history, with the run's last sample as its last row.
    pub fn finish(mut self) -> AdaptationHistory {
        if self.pending {
            let last = std::mem::take(&mut self.last);
            self.push(last[0], last[1], &last[2..]);
        }
        self.history
    }
}

impl RunObserver for AdaptationRecorder {
    fn sample(&mut self, s: &Sample<'_>) {
        if s.parameters.len() != self.history.values.len() {
            return;
        }
        if s.k.is_multiple_of(self.history.stride) {
            self.push(s.t, s.uf_active, s.parameters);
            self.pending = false;
        } else {
            self.last[0] = s.t;
            self.last[1] = s.uf_active;
            self.last[2..].copy_from_slice(s.parameters);
            self.pending = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: usize, p: &[f64]) -> Sample<'_> {
        Sample {
            k,
            t: k as f64 * 0.5,
            d: &[],
            z1: &[],
            z2: &[],
            y: &[],
            u: &[],
            uf: &[],
            uf_active: 1.0 - 0.01 * k as f64,
            parameters: p,
            outputs: &[],
            reference: &[],
            f_m: &[],
            u_da: &[],
        }
    }

    #[test]
    fn names_follow_vec_w_and_the_channels() {
        let w = AdaptedParameters::Weights {
            n_basis: 2,
            n_outputs: 2,
        };
        assert_eq!(w.names(), ["w1_1", "w2_1", "w1_2", "w2_2"]);
        assert_eq!(w.csv_columns()[..3], ["t", "weight_norm", "uf_active"]);
        let a = AdaptedParameters::AtsCoefficients { channels: 2 };
        assert_eq!(a.names(), ["a0_1", "a1_1", "a2_1", "a0_2", "a1_2", "a2_2"]);
        assert_eq!(a.csv_columns()[0], "t");
        assert_eq!(a.csv_columns().len(), 7);
    }

    #[test]
    fn the_grid_and_the_last_sample() {
        assert_eq!(adaptation_stride(0), 1);
        assert_eq!(adaptation_stride(ADAPTATION_ROWS - 1), 1);
        assert_eq!(adaptation_stride(ADAPTATION_ROWS), 2);
        assert_eq!(adaptation_stride(168_674), 85);
        let kind = AdaptedParameters::Weights {
            n_basis: 1,
            n_outputs: 2,
        };
        // 4500 samples: stride 3, rows k = 0, 3, ..., 4497 and the last, 4499
        let mut r = AdaptationRecorder::new(kind, 4499);
        let cap: Vec<usize> = r.history.values.iter().map(Vec::capacity).collect();
        for k in 0..4500 {
            let p = [k as f64, -(k as f64)];
            r.sample(&sample(k, &p));
        }
        let h = r.finish();
        assert_eq!(h.stride, 3);
        assert_eq!(h.len(), 1500 + 1);
        assert!(h.len() <= ADAPTATION_ROWS + 1);
        assert_eq!(h.t[1], 1.5);
        assert_eq!(h.row(0), [0.0, 0.0]);
        assert_eq!(h.row(h.len() - 1), [4499.0, -4499.0]);
        assert_eq!(*h.t.last().unwrap(), 4499.0 * 0.5);
        assert_eq!(h.weight_norm[1], (18.0f64).sqrt());
        assert_eq!(h.uf_active[1], 1.0 - 0.03);
        // the buffers never grew
        let after: Vec<usize> = h.values.iter().map(Vec::capacity).collect();
        assert_eq!(cap, after);
        // a run whose last sample is on the grid has no extra row
        let mut r = AdaptationRecorder::new(kind, 4499);
        for k in 0..=3 {
            r.sample(&sample(k, &[1.0, 2.0]));
        }
        let h = r.finish();
        assert_eq!(h.t, [0.0, 1.5]);
    }

    #[test]
    fn ats_rows_have_no_norm_column() {
        let kind = AdaptedParameters::AtsCoefficients { channels: 1 };
        let mut r = AdaptationRecorder::new(kind, 10);
        r.sample(&sample(0, &[1.0, 5e-3, 1.25e-5]));
        let h = r.finish();
        assert!(h.weight_norm.is_empty() && h.uf_active.is_empty());
        assert_eq!(h.row(0), [1.0, 5e-3, 1.25e-5]);
    }
}
