//! The error spectrum of a run: Welch's averaged periodogram of the DSS error `y_i`, for any
//! excitation (not only chirps), computed while the run goes ([`WelchAccumulator`], a
//! [`RunObserver`] with bounded memory) or from a slice ([`welch`]).
//!
//! # Definition (Welch 1967; exactly `scipy.signal.welch`)
//! For samples `x[0..N)` at period `ts` (`fs = 1 / ts`), a segment length `n` (a power of
//! two) and an overlap of `n / 2` (step `s = n / 2`), segment `j = 0..M`,
//! `M = (N - n/2) div (n/2)` (whole segments only), holds `x[j s .. j s + n)`. Each segment
//! loses its mean (`detrend = 'constant'`), is multiplied by the periodic Hann window
//!
//! ```text
//! (1)  w[k] = 0.5 - 0.5 cos(2 π k / n),  k = 0..n      (scipy.signal.get_window('hann', n))
//! ```
//!
//! and transformed, `X_j[m] = Σ_k w[k] (x[j s + k] - mean_j) e^{-2πi k m / n}`. The one-sided
//! power spectral density at `f_m = m fs / n`, `m = 0..=n/2`, is
//!
//! ```text
//! (2)  P[m] = c_m / (fs Σ_k w[k]²) · (1/M) Σ_j |X_j[m]|²,   c_0 = c_{n/2} = 1, else c_m = 2
//! ```
//!
//! (`scaling = 'density'`, `average = 'mean'`), in units of `x²` per Hz: m²/Hz for the DSS
//! error `y` (m). With this scaling `Σ_m P[m] fs / n = (1/M) Σ_j Σ_k w² (x - mean_j)² / Σ_k w²`
//! (Parseval): the window-weighted mean square, `A² / 2` for a sine of amplitude `A` on a bin.
//!
//! # Segment length
//! [`nperseg_for`]: the largest power of two `<= min(4096, N / 8)`, at least 16 (so about 15
//! averaged segments or more on long runs, a resolution `fs / n` of 0.24 Hz at 1 kHz and 4096).
//! A run of fewer than 16 samples has no spectrum. The accumulator takes `N` from the planned
//! run length; a run that stops early averages the segments complete by then (none: no
//! spectrum).
//!
//! # Cost
//! The accumulator keeps a ring of the last `n` samples and the running sum of `|X|²` per
//! channel (`O(n)` memory per channel, independent of the run length); every `n / 2` samples
//! it transforms one segment per channel (a radix-2 FFT, `O(n log n)`): about `2 log2 n`
//! butterflies per sample and channel. It allocates nothing after construction.

use super::executor::{RunObserver, Sample};

/// Largest segment length [`nperseg_for`] chooses.
pub const MAX_NPERSEG: usize = 4096;
/// Smallest segment length; a run shorter than this has no spectrum.
pub const MIN_NPERSEG: usize = 16;

/// The segment length for `n_samples` samples (module docs): the largest power of two
/// `<= min(4096, n_samples / 8)`, at least 16; `None` when `n_samples < 16`.
pub fn nperseg_for(n_samples: usize) -> Option<usize> {
    if n_samples < MIN_NPERSEG {
        return None;
    }
    let cap = (n_samples / 8).min(MAX_NPERSEG);
    let mut n = MIN_NPERSEG;
    while 2 * n <= cap {
        n *= 2;
    }
    Some(n)
}

/// A segment length that is not a power of two `>= 2`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("Welch segment length {nperseg} is not a power of two >= 2")]
pub struct NpersegError {
    /// The length asked for.
    pub nperseg: usize,
}

/// The Welch PSD of each DSS error channel of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorSpectrum {
    /// Sample period `ts` (s).
    pub ts: f64,
    /// Segment length `n` (samples).
    pub nperseg: usize,
    /// Number of averaged segments `M`.
    pub segments: usize,
    /// Frequencies `f_m = m / (n ts)`, `m = 0..=n/2` (Hz), up to Nyquist `1 / (2 ts)`.
    pub freq_hz: Vec<f64>,
    /// One-sided PSD (2) of `y_i` per channel, one value per frequency (m²/Hz).
    pub psd: Vec<Vec<f64>>,
}

/// The frequencies of a one-sided spectrum of segment length `n` (as `numpy.fft.rfftfreq`:
/// `m · (1 / (n ts))`).
pub fn frequencies(ts: f64, nperseg: usize) -> Vec<f64> {
    let df = 1.0 / (nperseg as f64 * ts);
    (0..=nperseg / 2).map(|m| m as f64 * df).collect()
}

/// A radix-2 FFT of fixed length with its twiddles, the Hann window and work buffers.
#[derive(Debug, Clone)]
struct Periodogram {
    n: usize,
    window: Vec<f64>,
    /// `e^{-2πi k / n}`, `k = 0..n/2` (real and imaginary parts).
    tw_re: Vec<f64>,
    tw_im: Vec<f64>,
    re: Vec<f64>,
    im: Vec<f64>,
    /// `1 / (fs Σ w²)` of (2).
    scale: f64,
}

impl Periodogram {
    fn new(n: usize, ts: f64) -> Result<Self, NpersegError> {
        if n < 2 || !n.is_power_of_two() {
            return Err(NpersegError { nperseg: n });
        }
        let tau = 2.0 * std::f64::consts::PI / n as f64;
        let window: Vec<f64> = (0..n).map(|k| 0.5 - 0.5 * (tau * k as f64).cos()).collect();
        let fs = 1.0 / ts;
        let s2: f64 = window.iter().map(|w| w * w).sum();
        Ok(Self {
            n,
            tw_re: (0..n / 2).map(|k| (tau * k as f64).cos()).collect(),
            tw_im: (0..n / 2).map(|k| -(tau * k as f64).sin()).collect(),
            window,
            re: vec![0.0; n],
            im: vec![0.0; n],
            scale: 1.0 / (fs * s2),
        })
    }

    /// In-place iterative radix-2 decimation-in-time FFT of `(re, im)`.
    fn fft(&mut self) {
        let n = self.n;
        let bits = n.trailing_zeros();
        if bits == 0 {
            return;
        }
        for i in 0..n {
            let j = i.reverse_bits() >> (usize::BITS - bits);
            if j > i {
                self.re.swap(i, j);
                self.im.swap(i, j);
            }
        }
        let mut len = 2;
        while len <= n {
            let half = len / 2;
            let stride = n / len;
            for start in (0..n).step_by(len) {
                for k in 0..half {
                    let (wr, wi) = (self.tw_re[k * stride], self.tw_im[k * stride]);
                    let (a, b) = (start + k, start + k + half);
                    let (br, bi) = (self.re[b], self.im[b]);
                    let (tr, ti) = (wr * br - wi * bi, wr * bi + wi * br);
                    self.re[b] = self.re[a] - tr;
                    self.im[b] = self.im[a] - ti;
                    self.re[a] += tr;
                    self.im[a] += ti;
                }
            }
            len *= 2;
        }
    }

    /// Adds `c_m |X[m]|²` (2) of the segment `seg` (length `n`) to `acc` (`n/2 + 1`).
    fn add_segment(&mut self, seg: &[f64], acc: &mut [f64]) {
        let mean = seg.iter().sum::<f64>() / self.n as f64;
        for ((re, w), x) in self.re.iter_mut().zip(&self.window).zip(seg) {
            *re = w * (x - mean);
        }
        self.im.fill(0.0);
        self.fft();
        let last = self.n / 2;
        for (m, a) in acc.iter_mut().enumerate() {
            let p = self.re[m] * self.re[m] + self.im[m] * self.im[m];
            *a += if m == 0 || m == last { p } else { 2.0 * p };
        }
    }

    /// The PSD (2) from the sums of `segments` segments.
    fn finish(&self, acc: &[f64], segments: usize) -> Vec<f64> {
        let f = self.scale / segments as f64;
        acc.iter().map(|a| a * f).collect()
    }
}

/// The Welch PSD (2) of `x` sampled at `ts` with segments of `nperseg` samples: one value
/// per frequency of [`frequencies`] (units of `x²`/Hz); `Ok(None)` when `x` is shorter than
/// one segment.
///
/// # Errors
/// [`NpersegError`] when `nperseg` is not a power of two `>= 2`.
pub fn welch(x: &[f64], ts: f64, nperseg: usize) -> Result<Option<Vec<f64>>, NpersegError> {
    let mut p = Periodogram::new(nperseg, ts)?;
    let step = nperseg / 2;
    let mut acc = vec![0.0; nperseg / 2 + 1];
    let mut segments = 0;
    let mut start = 0;
    while start + nperseg <= x.len() {
        p.add_segment(&x[start..start + nperseg], &mut acc);
        segments += 1;
        start += step;
    }
    Ok((segments > 0).then(|| p.finish(&acc, segments)))
}

/// The streaming Welch PSD of the DSS error `y` of a run (module docs): a [`RunObserver`]
/// holding `O(nperseg)` numbers per channel.
#[derive(Debug, Clone)]
pub struct WelchAccumulator {
    ts: f64,
    p: Periodogram,
    /// The last `n` samples of each channel, oldest at `pos` once full.
    ring: Vec<Vec<f64>>,
    /// The running sums of `c_m |X_j[m]|²` per channel.
    acc: Vec<Vec<f64>>,
    /// A segment in time order.
    seg: Vec<f64>,
    pos: usize,
    count: usize,
    segments: usize,
}

impl WelchAccumulator {
    /// An accumulator for `n_channels` error channels of a run of `planned_samples` samples
    /// at `ts`, with the segment length of [`nperseg_for`]; `None` for a run too short for
    /// one segment.
    pub fn for_run(ts: f64, n_channels: usize, planned_samples: usize) -> Option<Self> {
        let n = nperseg_for(planned_samples)?;
        Self::with_nperseg(ts, n_channels, n).ok()
    }

    /// An accumulator with segments of `nperseg` samples.
    ///
    /// # Errors
    /// [`NpersegError`] when `nperseg` is not a power of two `>= 2`.
    pub fn with_nperseg(ts: f64, n_channels: usize, nperseg: usize) -> Result<Self, NpersegError> {
        let p = Periodogram::new(nperseg, ts)?;
        Ok(Self {
            ts,
            ring: vec![vec![0.0; nperseg]; n_channels],
            acc: vec![vec![0.0; nperseg / 2 + 1]; n_channels],
            seg: vec![0.0; nperseg],
            p,
            pos: 0,
            count: 0,
            segments: 0,
        })
    }

    /// The segment length.
    pub fn nperseg(&self) -> usize {
        self.p.n
    }

    /// Adds one sample of every channel (`y.len()` must be the channel count; extra values
    /// are ignored, missing channels keep their last value).
    pub fn push(&mut self, y: &[f64]) {
        let n = self.p.n;
        for (ring, &v) in self.ring.iter_mut().zip(y) {
            ring[self.pos] = v;
        }
        self.pos = (self.pos + 1) % n;
        self.count += 1;
        if self.count >= n && (self.count - n).is_multiple_of(n / 2) {
            for (ring, acc) in self.ring.iter().zip(self.acc.iter_mut()) {
                // oldest sample at pos
                let (new, old) = ring.split_at(self.pos);
                self.seg[..old.len()].copy_from_slice(old);
                self.seg[old.len()..].copy_from_slice(new);
                self.p.add_segment(&self.seg, acc);
            }
            self.segments += 1;
        }
    }

    /// Segments averaged so far.
    pub fn segments(&self) -> usize {
        self.segments
    }

    /// The spectrum of the samples so far, `None` before the first whole segment.
    pub fn spectrum(&self) -> Option<ErrorSpectrum> {
        (self.segments > 0).then(|| ErrorSpectrum {
            ts: self.ts,
            nperseg: self.p.n,
            segments: self.segments,
            freq_hz: frequencies(self.ts, self.p.n),
            psd: self
                .acc
                .iter()
                .map(|a| self.p.finish(a, self.segments))
                .collect(),
        })
    }
}

impl RunObserver for WelchAccumulator {
    fn sample(&mut self, s: &Sample<'_>) {
        self.push(s.y);
    }
}

/// No accumulator (a run too short for one segment) observes nothing.
impl RunObserver for Option<WelchAccumulator> {
    fn sample(&mut self, s: &Sample<'_>) {
        if let Some(w) = self {
            w.push(s.y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The DFT by its definition, O(n²).
    fn dft(x: &[f64]) -> Vec<(f64, f64)> {
        let n = x.len();
        (0..n)
            .map(|m| {
                x.iter().enumerate().fold((0.0, 0.0), |(r, i), (k, &v)| {
                    let a = -2.0 * std::f64::consts::PI * ((k * m) % n) as f64 / n as f64;
                    (r + v * a.cos(), i + v * a.sin())
                })
            })
            .collect()
    }

    #[test]
    fn fft_matches_the_dft() {
        for n in [2usize, 4, 8, 64, 256] {
            let mut p = Periodogram::new(n, 1.0).unwrap();
            let x: Vec<f64> = (0..n)
                .map(|k| ((k * 7 + 3) % 11) as f64 - 5.0 + (k as f64 * 0.3).sin())
                .collect();
            p.re.copy_from_slice(&x);
            p.im.iter_mut().for_each(|v| *v = 0.0);
            p.fft();
            let scale = x.iter().map(|v| v.abs()).sum::<f64>();
            for (m, (r, i)) in dft(&x).into_iter().enumerate() {
                assert!((p.re[m] - r).abs() <= 1e-13 * scale, "n {n} m {m}");
                assert!((p.im[m] - i).abs() <= 1e-13 * scale, "n {n} m {m}");
            }
        }
    }

    #[test]
    fn segment_lengths_follow_the_rule() {
        assert_eq!(nperseg_for(15), None);
        assert_eq!(nperseg_for(16), Some(16));
        assert_eq!(nperseg_for(255), Some(16));
        assert_eq!(nperseg_for(256), Some(32));
        assert_eq!(nperseg_for(2001), Some(128));
        assert_eq!(nperseg_for(20_001), Some(2048));
        assert_eq!(nperseg_for(32_768), Some(4096));
        assert_eq!(nperseg_for(10_000_000), Some(4096));
        for n in [0, 1, 3, 12, 100] {
            assert!(Periodogram::new(n, 1e-3).is_err(), "{n}");
        }
        assert!(welch(&[1.0; 10], 1e-3, 12).is_err());
        assert_eq!(welch(&[1.0; 10], 1e-3, 16), Ok(None));
        assert!(WelchAccumulator::for_run(1e-3, 2, 15).is_none());
    }
}
