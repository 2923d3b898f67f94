//! The recorded signals of one run ([`Trace`]) and the observer that records them
//! ([`Recorder`]).

use super::executor::{RunObserver, Sample};

/// The recorded signals of one run, one vector per column, `len() = N + 1` samples (fewer
/// when the run stopped early), taken at `t_k = k ts`.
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
    /// The numerical substructure's outputs besides `z1` (a component plant's other floors,
    /// m); empty for the QM and `tf` plants.
    pub others: Vec<Vec<f64>>,
    /// The reference structure's outputs, `z1`'s and the others' order (m); empty without a
    /// reference structure.
    pub reference: Vec<Vec<f64>>,
}

impl Trace {
    /// An empty trace for `nd` excitation, `ny` error and `nu` control channels, with room for
    /// `cap` samples.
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
            others: Vec::new(),
            reference: Vec::new(),
        }
    }
    /// Number of samples recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Appends one sample.
    pub fn push(&mut self, s: &Sample<'_>) {
        self.t.push(s.t);
        for (col, &v) in self.d.iter_mut().zip(s.d) {
            col.push(v);
        }
        for i in 0..s.y.len() {
            self.z1[i].push(s.z1[i]);
            self.z2[i].push(s.z2[i]);
            self.y[i].push(s.y[i]);
        }
        for i in 0..s.u.len() {
            self.u[i].push(s.u[i]);
            self.uf[i].push(s.uf[i]);
        }
        let others = s.outputs.get(s.y.len()..).unwrap_or(&[]);
        push_columns(&mut self.others, others, self.t.capacity());
        push_columns(&mut self.reference, s.reference, self.t.capacity());
    }
}

/// Appends `values` to one column each, making the columns at the first sample.
fn push_columns(cols: &mut Vec<Vec<f64>>, values: &[f64], cap: usize) {
    if cols.len() != values.len() {
        *cols = values.iter().map(|_| Vec::with_capacity(cap)).collect();
    }
    for (col, &v) in cols.iter_mut().zip(values) {
        col.push(v);
    }
}

impl Trace {
    /// The floors of a structure: `z1` then the other outputs (the numerical substructure's
    /// `y_n`).
    pub fn floors(&self) -> Vec<&[f64]> {
        self.z1
            .iter()
            .chain(self.others.iter())
            .map(Vec::as_slice)
            .collect()
    }
}

/// The observer that fills a [`Trace`] with every sample the run keeps.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// What was recorded so far.
    pub trace: Trace,
}

impl Recorder {
    /// A recorder with room for `cap` samples.
    pub fn new(ts: f64, nd: usize, ny: usize, nu: usize, cap: usize) -> Self {
        Self {
            trace: Trace::with_channels(ts, nd, ny, nu, cap),
        }
    }
}

impl RunObserver for Recorder {
    fn sample(&mut self, s: &Sample<'_>) {
        self.trace.push(s);
    }
}
