//! The recorded signals of one run ([`Trace`]), the observer that records them
//! ([`Recorder`]), in full or bounded to a number of rows, and the observer that
//! accumulates the run's metrics as it runs ([`MetricsRecorder`]).
//!
//! A bounded trace of a run longer than its bound keeps, of every bucket of `k` consecutive
//! samples, four rows: the first sample, the smallest and the largest value of every
//! column, and the last sample (the M4 decimation of a line plot: the envelope a figure
//! draws, per pixel column, is that of the full run as long as a bucket is narrower than a
//! pixel column). The extreme rows are placed at 1/3 and 2/3 of the bucket. The running ISE
//! is a column of the trace, integrated at the full rate, so it is exact at every kept row.
//! Metrics never come from a bounded trace: [`MetricsRecorder`] accumulates them from every
//! sample.

use super::criteria::{Criteria, CriteriaAccumulator, CriteriaError};
use super::executor::{RunObserver, Sample};
use super::metrics::{MetricsError, SyncAccumulator, SyncMetrics};

/// The recorded signals of one run, one vector per column, `len()` rows: every sample
/// `t_k = k ts` (`N + 1`, fewer when the run stopped early) or, for a bounded trace of a
/// longer run, four rows per bucket of [`decimation`](Self::decimation) samples (module
/// documentation).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Sample period `ts` (s).
    pub ts: f64,
    /// Sample times `t_k = k ts` (s).
    pub t: Vec<f64>,
    /// Excitation `d[k]` per channel (m).
    pub d: Vec<Vec<f64>>,
    /// Numerical-substructure outputs `z1[k]` (m).
    pub z1: Vec<Vec<f64>>,
    /// Measured physical-substructure outputs `z2[k]` (m).
    pub z2: Vec<Vec<f64>>,
    /// DSS error `y[k] = z1[k] - z2[k]` (m).
    pub y: Vec<Vec<f64>>,
    /// Applied control `u[k]` (actuator demand).
    pub u: Vec<Vec<f64>>,
    /// NN compensation `u_f[k]` (0 without a compensator).
    pub uf: Vec<Vec<f64>>,
    /// The guard's fade factor of `u_f[k]` (0..1; 1 for a row without a guard).
    pub uf_active: Vec<f64>,
    /// Running ISE `∫_0^{t_k} y_i² dt` per channel (m² s; trapezoid rule at the full rate,
    /// as [`super::metrics::running_ise`]).
    pub ise: Vec<Vec<f64>>,
    /// The numerical substructure's outputs besides `z1` (a component plant's other floors,
    /// m); empty for the QM and `tf` plants.
    pub others: Vec<Vec<f64>>,
    /// The reference structure's outputs, `z1`'s and the others' order (m); empty without a
    /// reference structure.
    pub reference: Vec<Vec<f64>>,
    /// A component plant's measured interface force as the numerical substructure receives
    /// it (N, per interface channel, [`Sample::f_m`]); empty for the other plants.
    pub f_m: Vec<Vec<f64>>,
    /// A component plant's command after the D/A converter (per control channel,
    /// [`Sample::u_da`]); empty for the other plants.
    pub u_da: Vec<Vec<f64>>,
    /// Samples per bucket of a bounded trace (four rows each); 1 when every sample is a row.
    pub decimation: usize,
}

impl Trace {
    /// An empty trace for `nd` excitation, `ny` error and `nu` control channels, with room for
    /// `cap` rows.
    pub fn with_channels(ts: f64, nd: usize, ny: usize, nu: usize, cap: usize) -> Self {
        let cols = |n: usize| (0..n).map(|_| Vec::with_capacity(cap)).collect::<Vec<_>>();
        Self {
            ts,
            t: Vec::with_capacity(cap),
            d: cols(nd),
            z1: cols(ny),
            z2: cols(ny),
            y: cols(ny),
            u: cols(nu),
            uf: cols(nu),
            uf_active: Vec::with_capacity(cap),
            ise: cols(ny),
            others: Vec::new(),
            reference: Vec::new(),
            f_m: Vec::new(),
            u_da: Vec::new(),
            decimation: 1,
        }
    }
    /// Number of rows recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// True when every sample of the run is a row (not a bounded trace of a longer run).
    pub fn is_full_rate(&self) -> bool {
        self.decimation <= 1
    }

    /// The floors of a structure: `z1` then the other outputs (the numerical substructure's
    /// `y_n`).
    pub fn floors(&self) -> Vec<&[f64]> {
        self.z1
            .iter()
            .chain(self.others.iter())
            .map(Vec::as_slice)
            .collect()
    }

    /// The columns in the order of a flat row ([`flat_row`]): `d, z1, z2, y, u, uf,
    /// uf_active, ise, others, reference, f_m, u_da`.
    fn columns_mut(&mut self) -> impl Iterator<Item = &mut Vec<f64>> {
        self.d
            .iter_mut()
            .chain(self.z1.iter_mut())
            .chain(self.z2.iter_mut())
            .chain(self.y.iter_mut())
            .chain(self.u.iter_mut())
            .chain(self.uf.iter_mut())
            .chain(std::iter::once(&mut self.uf_active))
            .chain(self.ise.iter_mut())
            .chain(self.others.iter_mut())
            .chain(self.reference.iter_mut())
            .chain(self.f_m.iter_mut())
            .chain(self.u_da.iter_mut())
    }

    /// Appends one row, `values` in the order of [`flat_row`].
    fn push_row(&mut self, t: f64, values: &[f64]) {
        self.t.push(t);
        for (col, &v) in self.columns_mut().zip(values) {
            col.push(v);
        }
    }

    /// Makes the `others`, `reference`, `f_m` and `u_da` columns for the first sample
    /// (each with room for `cap` rows: recording does not reallocate).
    fn open_extra_columns(&mut self, s: &Sample<'_>, cap: usize) {
        let cols = |n: usize| (0..n).map(|_| Vec::with_capacity(cap)).collect::<Vec<_>>();
        self.others = cols(s.outputs.len().saturating_sub(s.y.len()));
        self.reference = cols(s.reference.len());
        self.f_m = cols(s.f_m.len());
        self.u_da = cols(s.u_da.len());
    }
}

/// The running ISE of every channel, integrated sample by sample (trapezoid rule, the sums
/// of [`super::metrics::running_ise`] in the same order).
#[derive(Debug, Clone)]
pub struct RunningIse {
    ts: f64,
    acc: Vec<f64>,
    prev_sq: Vec<f64>,
    started: bool,
}

impl RunningIse {
    /// Zero for `ny` channels at sample period `ts`.
    pub fn new(ts: f64, ny: usize) -> Self {
        Self {
            ts,
            acc: vec![0.0; ny],
            prev_sq: vec![0.0; ny],
            started: false,
        }
    }
    /// Integrates up to the sample `y` and returns `∫ y_i² dt` so far per channel.
    pub fn push(&mut self, y: &[f64]) -> &[f64] {
        for ((a, p), &v) in self.acc.iter_mut().zip(&mut self.prev_sq).zip(y) {
            let sq = v * v;
            if self.started {
                *a += 0.5 * self.ts * (*p + sq);
            }
            *p = sq;
        }
        self.started = true;
        &self.acc
    }
}

/// Appends the values of one sample in the column order of a trace and of
/// `timeseries-*.csv` after `t`: `d, z1, z2, y, u, uf, uf_active, ise, others, reference,
/// f_m, u_da`.
pub fn flat_row(s: &Sample<'_>, ise: &[f64], row: &mut Vec<f64>) {
    row.extend_from_slice(s.d);
    row.extend_from_slice(s.z1);
    row.extend_from_slice(s.z2);
    row.extend_from_slice(s.y);
    row.extend_from_slice(s.u);
    row.extend_from_slice(s.uf);
    row.push(s.uf_active);
    row.extend_from_slice(ise);
    row.extend_from_slice(s.outputs.get(s.y.len()..).unwrap_or(&[]));
    row.extend_from_slice(s.reference);
    row.extend_from_slice(s.f_m);
    row.extend_from_slice(s.u_da);
}

/// One bucket of the M4 decimation (module documentation): the first, smallest, largest
/// and last value of every column of the rows pushed, given back as at most four rows.
/// Allocation-free once its buffers have the width of a row.
#[derive(Debug, Clone, Default)]
pub struct M4Bucket {
    count: usize,
    t0: f64,
    t1: f64,
    first: Vec<f64>,
    min: Vec<f64>,
    max: Vec<f64>,
    last: Vec<f64>,
}

impl M4Bucket {
    /// Rows pushed since the last flush.
    pub fn len(&self) -> usize {
        self.count
    }

    /// `true` when nothing was pushed since the last flush.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Adds the row `row` at time `t`.
    pub fn push(&mut self, t: f64, row: &[f64]) {
        if self.count == 0 {
            self.t0 = t;
            for v in [&mut self.first, &mut self.min, &mut self.max] {
                v.clear();
                v.extend_from_slice(row);
            }
        } else {
            for ((lo, hi), &v) in self.min.iter_mut().zip(&mut self.max).zip(row) {
                *lo = lo.min(v);
                *hi = hi.max(v);
            }
        }
        self.last.clear();
        self.last.extend_from_slice(row);
        self.t1 = t;
        self.count += 1;
    }

    /// Gives the bucket's rows to `emit` (the first; the minima and maxima at 1/3 and 2/3
    /// of its span when it has three rows or more; the last when it has two or more) and
    /// empties it.
    pub fn flush(&mut self, mut emit: impl FnMut(f64, &[f64])) {
        let (c, t0, t1) = (self.count, self.t0, self.t1);
        if c == 0 {
            return;
        }
        emit(t0, &self.first);
        if c >= 3 {
            emit(t0 + (t1 - t0) / 3.0, &self.min);
            emit(t0 + 2.0 * (t1 - t0) / 3.0, &self.max);
        }
        if c >= 2 {
            emit(t1, &self.last);
        }
        self.count = 0;
    }
}

/// The observer that fills a [`Trace`]: every sample ([`new`](Self::new)), or at most a
/// number of rows ([`bounded`](Self::bounded)). Allocation-free per sample once the first
/// sample has sized its buffers.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    trace: Trace,
    cap: usize,
    ise: Option<RunningIse>,
    row: Vec<f64>,
    bucket: Option<M4Bucket>,
}

impl Recorder {
    /// A recorder of every sample, with room for `cap` samples.
    pub fn new(ts: f64, nd: usize, ny: usize, nu: usize, cap: usize) -> Self {
        Self {
            trace: Trace::with_channels(ts, nd, ny, nu, cap),
            cap,
            ise: Some(RunningIse::new(ts, ny)),
            row: Vec::new(),
            bucket: None,
        }
    }

    /// A recorder of a run of `n_samples + 1` samples that keeps at most `max_rows` rows
    /// (at least 8): every sample when they fit, else four rows per bucket of
    /// `k = ceil((n_samples + 1) / (max_rows / 4))` samples (module documentation).
    pub fn bounded(
        ts: f64,
        (nd, ny, nu): (usize, usize, usize),
        n_samples: usize,
        max_rows: usize,
    ) -> Self {
        let max_rows = max_rows.max(8);
        let n = n_samples.saturating_add(1);
        if n <= max_rows {
            return Self::new(ts, nd, ny, nu, n);
        }
        let buckets = max_rows / 4;
        let k = n.div_ceil(buckets);
        let mut r = Self::new(ts, nd, ny, nu, 4 * n.div_ceil(k));
        r.trace.decimation = k;
        r.bucket = Some(M4Bucket::default());
        r
    }

    /// The rows recorded so far (a bounded recorder's unfinished bucket not yet included).
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// The trace recorded so far (a bounded recorder's last bucket included).
    pub fn into_trace(mut self) -> Trace {
        if let Some(b) = &mut self.bucket {
            let trace = &mut self.trace;
            b.flush(|t, row| trace.push_row(t, row));
        }
        self.trace
    }
}

impl RunObserver for Recorder {
    fn sample(&mut self, s: &Sample<'_>) {
        if self.trace.is_empty() && self.bucket.as_ref().is_none_or(M4Bucket::is_empty) {
            self.trace.open_extra_columns(s, self.cap);
        }
        let ise = match &mut self.ise {
            Some(i) => i.push(s.y),
            None => &[],
        };
        self.row.clear();
        flat_row(s, ise, &mut self.row);
        match &mut self.bucket {
            None => self.trace.push_row(s.t, &self.row),
            Some(b) => {
                b.push(s.t, &self.row);
                if b.len() == self.trace.decimation {
                    let trace = &mut self.trace;
                    b.flush(|t, row| trace.push_row(t, row));
                }
            }
        }
    }
}

/// The metrics of a run, accumulated from every sample while it ran.
#[derive(Debug, Clone)]
pub struct RunMetrics {
    /// Samples the run kept.
    pub samples: usize,
    /// [`SyncMetrics`] of every channel (`y = z1 - z2`, `z1` the reference).
    pub sync: Result<Vec<SyncMetrics>, MetricsError>,
    /// The vRTHS criteria J1-J9 of a plant with a reference structure (`x_m = z2_1`, the
    /// floors `z1, others` against the reference), rounded as published; `None` without a
    /// reference structure.
    pub criteria: Option<Result<Criteria, CriteriaError>>,
}

impl RunMetrics {
    /// The metrics of a full-rate trace made elsewhere (e.g. a recorded test), from its
    /// slices: the same numbers as a [`MetricsRecorder`] fed with its samples.
    pub fn of_trace(trace: &Trace) -> Self {
        let sync = trace
            .z1
            .iter()
            .zip(&trace.z2)
            .map(|(z1, z2)| super::metrics::sync_metrics(z1, z2, trace.ts))
            .collect();
        let criteria = (!trace.reference.is_empty()).then(|| {
            let refs: Vec<&[f64]> = trace.reference.iter().map(Vec::as_slice).collect();
            let x_m = trace.z2.first().map_or(&[][..], Vec::as_slice);
            Criteria::from_series(trace.ts, x_m, &trace.floors(), &refs)
        });
        Self {
            samples: trace.len(),
            sync,
            criteria,
        }
    }
}

/// The observer that accumulates [`RunMetrics`] in memory that does not grow with the run.
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    ts: f64,
    sync: SyncAccumulator,
    criteria: Option<Result<CriteriaAccumulator, CriteriaError>>,
}

impl MetricsRecorder {
    /// An empty recorder of `ny` channels at sample period `ts` (s).
    pub fn new(ts: f64, ny: usize) -> Self {
        Self {
            ts,
            sync: SyncAccumulator::new(ts, ny),
            criteria: None,
        }
    }

    /// The metrics of the samples seen.
    pub fn finish(&self) -> RunMetrics {
        RunMetrics {
            samples: self.sync.len(),
            sync: self.sync.finish(),
            criteria: self
                .criteria
                .as_ref()
                .map(|c| c.as_ref().map_err(|e| *e).and_then(|c| c.finish())),
        }
    }
}

impl RunObserver for MetricsRecorder {
    fn sample(&mut self, s: &Sample<'_>) {
        if self.sync.is_empty() && !s.reference.is_empty() {
            self.criteria = Some(CriteriaAccumulator::new(self.ts, s.reference.len()));
        }
        self.sync.push(s.z1, s.z2);
        if let (Some(Ok(c)), Some(&x_m)) = (&mut self.criteria, s.z2.first()) {
            c.push(x_m, s.outputs, s.reference);
        }
    }
}
