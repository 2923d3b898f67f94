//! Issue #9: with a linear basis on the nominal `paper-linear` truth (configs/nominal.toml:
//! exact ZOH truth, ideal sensors), the weights that `lqr-nn-composite` learns in the REAL
//! sampled-data closed loop (`run_controller`: truth, numerical substructure, discretized
//! controller (39), the law in between) approach the model-inverse feedforward.
//!
//! Excitation: channel 1 (front) `A sin(w1 t + p1)` at 3 Hz, channel 2 (rear)
//! `A sin(w2 t + p2)` at 7 Hz, both after a 1 s raised-cosine ramp (a custom [`Excitation`]:
//! the scenario's `sine` has one frequency for all channels). With two taps per channel the
//! FIR from `d_c` to `u_f` has two real parameters per output, i.e. exactly one complex gain
//! per output at `w_c`; the learned FIR
//!
//! ```text
//! H_w[i, c](w) = s sum_j W[c taps + j, i] e^{-j w j m ts}       (u_f = W^T Phi, Phi = s d)
//! ```
//!
//! is compared at `w_c` with column `c` of two references computed here, neither from the
//! law nor from the simulation:
//!
//! 1. the continuous model inverse of the closed loop (12): `y = G_yd d + G_y,-uf (-u_f)`
//!    (`ClosedLoop::g_yd`, `g_y_neg_uf`, evaluated at `s = j w`), so `y = 0` needs
//!    `H* = G_y,-uf^{-1} G_yd` (= `-G_y,uf^{-1} G_yd` with `G_y,uf = -G_y,-uf`);
//! 2. the sampled-data model inverse `H*_d = -G_f(z)^{-1} G_d(z)`, `z = e^{j w ts}`, of the
//!    loop as one discrete linear system composed from the ZOH-discretized blocks (the
//!    composition of tests/sim/sim_nominal.rs, which that test checks against the simulation to
//!    1e-9): `G_d`, `G_f` from `d[k]`, `u_f[k]` to `y[k]`.
//!
//! Why the law must reach `H*_d` (not `H*`): at a constant-weight fixed point the Newton
//! step gives `L w = Q`, i.e. the windowed `Psi^T (y0 + Psi w) = 0`, and with constant
//! weights `Psi w = G_yu[u_f]`, so `y0 + Psi w = y` (the measured error): `y0 = y -
//! G_yu[u_f]` uses the same model `G_yu` as `Psi`, so the model cancels. With one complex
//! gain per output per frequency the system is square, hence `y = 0` at both excitation
//! frequencies: the fixed point is the real sampled loop's inverse, whatever the mismatch
//! between the law's `G_yu` (ZOH of the continuous (12)) and the sampled-data channel.
//! `delta` shifts no fixed point (it only slows the step). In the sinusoidal steady state
//! after the ramp what remains is convergence (`e^{-l t}` memory of the ramp) and rounding,
//! so the tolerance on `H*_d` is tight (first test). `H*` differs from `H*_d` by the
//! sampling (held `u`, `d`, `f`, ZOH-discretized controller), an `O(ts)` effect: the second
//! test shows the learned FIR tends to `H*` as `ts -> 0` at first order, with a third-order
//! Richardson extrapolation matching `H*` to 1e-4.
//!
//! Measured (`cargo test --release --test composite_inverse -- --nocapture`): learned vs
//! `H*_d` 2.7e-14 (3 Hz), 4.7e-14 (7 Hz); `u_f` vs `u_f*` 4.5e-14 relative RMS; ISE of the
//! last 5 s 5.9e-34 against 1.2e-6 (LQR); gap to `H*` at 1 kHz 2.0 % (3 Hz) and 7.5 % (7 Hz),
//! extrapolated to `ts = 0` 5.3e-6 and 2.7e-5. Both tests together run in about 1 s.

use std::f64::consts::PI;
use std::path::Path;

use crate::common::{Composition, composition};
use dss_nn::controller::ControllerKind;
use dss_nn::controller::DssController;
use dss_nn::model::PlantKind;
use dss_nn::nn::{BasisShape, CompositeLaw};
use dss_nn::scenario::Scenario;
use dss_nn::signal::Excitation;
use dss_nn::sim::Setup;
use dss_nn::sim::metrics::ise;
use dss_nn::sim::{Quiet, RunStatus, Trace, run_controller};
use dss_nn::truth::PhysicalSubstructure;
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

const TS: f64 = 1e-3;
const AMP: f64 = 2.5e-3;
const FREQ_HZ: [f64; 2] = [3.0, 7.0];
const PHASE: [f64; 2] = [0.3, -1.1];
const RAMP: f64 = 1.0;
const DURATION: f64 = 20.0;
const TAPS: usize = 2;
/// Tap spacing (s): 54 deg of phase at 3 Hz, 126 deg at 7 Hz between the two taps, so the
/// 2x2 real system per output and frequency is well conditioned.
const TAP_DELAY: f64 = 0.05;
const SCALE: f64 = 400.0;

/// `d_c(t) = A e(t) sin(w_c t + p_c)` with the raised-cosine ramp `e` over `[0, RAMP]`.
struct TwoSines;

impl TwoSines {
    fn omega(c: usize) -> f64 {
        2.0 * PI * FREQ_HZ[c]
    }
}

impl Excitation for TwoSines {
    fn n_channels(&self) -> usize {
        2
    }
    fn eval(&self, t: f64, out: &mut [f64]) {
        let env = if t < RAMP {
            0.5 * (1.0 - (PI * t / RAMP).cos())
        } else {
            1.0
        };
        for (c, o) in out.iter_mut().enumerate() {
            *o = AMP * env * (Self::omega(c) * t + PHASE[c]).sin();
        }
    }
    fn duration(&self) -> f64 {
        DURATION
    }
}

/// The nominal scenario at sample period `ts` with the linear-basis composite law.
fn setup(ts: f64) -> Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/nominal.toml");
    let mut sc = Scenario::load(&path).unwrap();
    assert_eq!(sc.sample_time, TS);
    assert_eq!(sc.plant, PlantKind::Qm);
    sc.sample_time = ts;
    sc.nn.composite = CompositeLaw {
        shape: BasisShape::Linear,
        input_scale: SCALE,
        taps: TAPS,
        tap_spacing: spacing(ts),
        bias: false,
        rate_taps: 0,
        velocity_taps: 0,
        ..CompositeLaw::default()
    };
    Setup::new(&sc).unwrap()
}

/// Tap spacing in samples at `ts`.
fn spacing(ts: f64) -> usize {
    (TAP_DELAY / ts).round() as usize
}

/// The loop of `run_controller` (src/sim/run.rs) written out, so that the controller (and
/// its learned weights) is still there at the end. Returns the controller and the `y`, `u_f`
/// traces (checked against `run_controller`'s by the caller).
fn run_loop(
    setup: &Setup,
    truth: &mut dyn PhysicalSubstructure,
    signal: &dyn Excitation,
) -> (DssController, Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let ts = setup.scenario().sample_time;
    let n_samples = (signal.duration() / ts).round() as usize;
    truth.reset();
    let mut ctrl = setup.controller(ControllerKind::LqrNnComposite).unwrap();
    let mut numerical = setup.numerical().clone();
    numerical.reset();
    let mut d = DVector::zeros(2);
    let mut z1 = DVector::zeros(2);
    let (mut z2, mut f, mut y, mut u, mut uf) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    let mut num_in = DVector::zeros(numerical.n_inputs());
    let (mut ys, mut ufs) = (vec![Vec::new(); 2], vec![Vec::new(); 2]);
    for k in 0..=n_samples {
        signal.eval(k as f64 * ts, d.as_mut_slice());
        truth.measure(&mut z2, &mut f);
        numerical.output(num_in.as_slice(), z1.as_mut_slice());
        for i in 0..2 {
            y[i] = z1[i] - z2[i];
        }
        assert!(ctrl.step(d.as_slice(), &y, &mut u, &mut uf).is_ok());
        for i in 0..2 {
            ys[i].push(y[i]);
            ufs[i].push(uf[i]);
        }
        if k == n_samples {
            break;
        }
        // QM plant: the numerical substructure is driven by [d; f], f held.
        num_in.rows_mut(0, 2).copy_from(&d);
        num_in[2] = f[0];
        num_in[3] = f[1];
        numerical.advance(num_in.as_slice());
        truth.advance(&u).unwrap();
    }
    (ctrl, ys, ufs)
}

/// One learning run in the real simulation at `ts`: the LQR-only and composite traces of
/// `run_controller` and the composite law's final `W` (`2 TAPS x 2`).
struct Learned {
    lqr: Trace,
    composite: Trace,
    w: DMatrix<f64>,
}

fn learn(setup: &Setup) -> Learned {
    let sc = &setup.scenario();
    let mut truth = setup.truth().unwrap();
    let mut run = |kind| {
        let r = run_controller(setup, kind, truth.as_mut(), &TwoSines, &mut Quiet).unwrap();
        assert_eq!(r.status, RunStatus::Completed, "{kind:?}");
        assert_eq!(
            r.trace.len(),
            (DURATION / sc.sample_time).round() as usize + 1
        );
        r.trace
    };
    let lqr = run(ControllerKind::Lqr);
    let composite = run(ControllerKind::LqrNnComposite);
    // The same loop written out here gives bit-identical traces, so its final weights are
    // those of the simulation.
    let (ctrl, ys, ufs) = run_loop(setup, truth.as_mut(), &TwoSines);
    assert_eq!(composite.y, ys);
    assert_eq!(composite.uf, ufs);
    let w = ctrl.nn().and_then(|nn| nn.composite()).unwrap().weights();
    assert_eq!(w.shape(), (2 * TAPS, 2));
    Learned { lqr, composite, w }
}

fn complex(m: &DMatrix<f64>) -> DMatrix<C64> {
    m.map(|v| C64::new(v, 0.0))
}

/// `H*_d(e^{j w ts}) = -G_f^{-1} G_d` of the composition.
fn sampled_inverse(comp: &Composition, omega: f64) -> DMatrix<C64> {
    let n = comp.m.nrows();
    let z = C64::from_polar(1.0, omega * comp.ts);
    let lu = (DMatrix::<C64>::identity(n, n) * z - complex(&comp.m)).lu();
    let h = complex(&comp.h_y);
    let g_d = &h * lu.solve(&complex(&comp.n_d)).unwrap();
    let g_f = &h * lu.solve(&complex(&comp.n_f)).unwrap();
    -g_f.lu().solve(&g_d).unwrap()
}

/// `H* = G_y,-uf(j w)^{-1} G_yd(j w)` of the continuous closed loop (12).
fn continuous_inverse(setup: &Setup, omega: f64) -> DMatrix<C64> {
    let s = C64::new(0.0, omega);
    let g_yd = setup.closed_loop().g_yd().eval(s).unwrap();
    let g_neg_uf = setup.closed_loop().g_y_neg_uf().eval(s).unwrap();
    g_neg_uf.lu().solve(&g_yd).unwrap()
}

/// Column `c` of a 2x2 matrix.
fn column(h: &DMatrix<C64>, c: usize) -> [C64; 2] {
    [h[(0, c)], h[(1, c)]]
}

/// Column `c` of the learned FIR's response at `omega` (module docs), taps `m` samples of
/// `ts` apart.
fn learned_column(w: &DMatrix<f64>, c: usize, omega: f64, ts: f64) -> [C64; 2] {
    let m = spacing(ts);
    let mut h = [C64::new(0.0, 0.0); 2];
    for (i, hi) in h.iter_mut().enumerate() {
        for j in 0..TAPS {
            let delay = C64::from_polar(1.0, -omega * (j * m) as f64 * ts);
            *hi += delay * (SCALE * w[(c * TAPS + j, i)]);
        }
    }
    h
}

/// `||a - b|| / ||b||` of two columns.
fn rel_err(a: &[C64; 2], b: &[C64; 2]) -> f64 {
    let num = ((a[0] - b[0]).norm_sqr() + (a[1] - b[1]).norm_sqr()).sqrt();
    let den = (b[0].norm_sqr() + b[1].norm_sqr()).sqrt();
    num / den
}

/// Steady-state `u_f*(t) = sum_c Im(H_c[:, c] A e^{j (w_c t + p_c)})` (`t >= RAMP`), `H_c`
/// the inverse at `w_c`.
fn steady_uf(h: &[DMatrix<C64>; 2], t: f64) -> [f64; 2] {
    let mut out = [0.0; 2];
    for (c, hc) in h.iter().enumerate() {
        let e = C64::from_polar(AMP, TwoSines::omega(c) * t + PHASE[c]);
        for (i, o) in out.iter_mut().enumerate() {
            *o += (hc[(i, c)] * e).im;
        }
    }
    out
}

/// Relative RMS of `u_f - u_f*` over samples `from..` of a trace.
fn uf_rel_rms(trace: &Trace, h: &[DMatrix<C64>; 2], from: usize) -> f64 {
    let (mut e2, mut r2) = (0.0, 0.0);
    for k in from..trace.len() {
        let want = steady_uf(h, trace.t[k]);
        for (i, wi) in want.iter().enumerate() {
            e2 += (trace.uf[i][k] - wi).powi(2);
            r2 += wi * wi;
        }
    }
    (e2 / r2).sqrt()
}

/// ISE of `y` summed over the channels, samples `from..`.
fn end_ise(y: &[Vec<f64>], from: usize, ts: f64) -> f64 {
    y.iter().map(|yi| ise(&yi[from..], ts)).sum()
}

/// Main check at the scenario's 1 kHz: in the real sampled loop the learned FIR equals the
/// sampled-data inverse `H*_d` at both excitation frequencies, `u_f` over the last second is
/// the steady-state `u_f*`, and the DSS error vanishes (ISE of the last 5 s against LQR).
///
/// Tolerances: `H*_d` and `u_f*` 1e-9 relative. After the 1 s ramp the excitation is two
/// pure sinusoids, the law's memory of the ramp decays as `e^{-l t}` (`l = 3 /s`: 1e-25
/// after 19 s) and its Newton step relaxes with `rate = 50 /s`, so what is left is rounding
/// (measured 5e-14); 1e-9 leaves a margin of 1e4 for other platforms' rounding. ISE: with
/// `y = 0` in steady state the composite ISE is rounding-level (measured 6e-34 m^2 s against
/// 1.2e-6 for LQR); asserted at <= 1e-12 of LQR's.
#[test]
fn linear_basis_in_sampled_loop_learns_sampled_data_inverse() {
    let setup = setup(TS);
    let learned = learn(&setup);
    let comp = composition(&setup);
    let h_d = [0, 1].map(|c| sampled_inverse(&comp, TwoSines::omega(c)));
    for (c, hd) in h_d.iter().enumerate() {
        let h_w = learned_column(&learned.w, c, TwoSines::omega(c), TS);
        let err = rel_err(&h_w, &column(hd, c));
        eprintln!(
            "{} Hz: learned {h_w:?}, H*_d {:?}, rel err {err:e}",
            FREQ_HZ[c],
            column(hd, c)
        );
        assert!(
            err <= 1e-9,
            "channel {c} ({} Hz): learned FIR {h_w:?} vs H*_d {:?}: rel err {err:e}",
            FREQ_HZ[c],
            column(hd, c)
        );
        // not trivially small: the feedforward is O(0.4) (u_f per unit s d)
        assert!(h_w[c].norm() > 0.3, "{h_w:?}");
    }

    let n = learned.composite.len();
    let rel = uf_rel_rms(&learned.composite, &h_d, n - 1000);
    eprintln!("u_f last second vs u_f*(H*_d): rel RMS {rel:e}");
    assert!(rel <= 1e-9, "u_f vs steady-state u_f*: rel RMS {rel:e}");

    let from = n - 5000;
    let ise_lqr = end_ise(&learned.lqr.y, from, TS);
    let ise_comp = end_ise(&learned.composite.y, from, TS);
    eprintln!("ISE last 5 s: lqr {ise_lqr:e}, composite {ise_comp:e}");
    assert!(ise_lqr > 1e-7, "LQR error not trivially small: {ise_lqr:e}");
    assert!(
        ise_comp <= 1e-12 * ise_lqr,
        "ISE last 5 s: composite {ise_comp:e} vs lqr {ise_lqr:e}"
    );
}

/// Against the continuous model inverse `H*` of (12): the learned FIR differs from it by the
/// sampling alone, a smooth function of `ts` that vanishes at `ts = 0`. Learning runs in the
/// real simulation at 1, 2 and 4 kHz (same tap delay in seconds):
///
/// - at every rate the learned FIR is the sampled-data inverse `H*_d(ts)` (1e-9, as above);
/// - the gap `|H_w - H*| / |H*|` is first order in `ts`: each halving of `ts` halves it
///   (ratio within 2 +- 0.25; measured 2.19, 2.09 at 3 Hz and 2.06, 2.03 at 7 Hz). A limit
///   other than `H*` would leave a constant gap (ratio -> 1);
/// - the three-point Richardson extrapolation `(H_w(ts) - 6 H_w(ts/2) + 8 H_w(ts/4)) / 3` to
///   `ts = 0` matches `H*` to 1e-5 relative at 3 Hz and 5e-5 at 7 Hz (measured 5.3e-6 and
///   2.7e-5, against gaps of 2.0 % and 7.5 % at 1 kHz, and 5.0e-4 / 1.1e-3 for the two-point
///   extrapolation of the finest pair, which cancels the `ts` term only): it passes only if
///   the `ts` and `ts^2` terms cancel, i.e. if the limit is `H*`;
/// - the README's gaps at 3 Hz, 2.0 / 0.91 / 0.44 % at 1 / 2 / 4 kHz, to their digits.
///
/// At 1 kHz the gap (2.0 % at 3 Hz, 7.5 % at 7 Hz) is 2.1 and 3.4 times the half-sample
/// phase `w ts / 2` of a single ZOH: `u`, `d` (into the wheels and the controller) and `f`
/// (into the wheels) are all held, and the controller (39) is a ZOH discretization.
#[test]
fn learned_feedforward_converges_to_continuous_inverse_as_ts_shrinks() {
    let tss = [TS, TS / 2.0, TS / 4.0];
    let runs = tss.map(|ts| {
        let setup = setup(ts);
        let l = learn(&setup);
        (setup, l)
    });
    for (c, hz) in FREQ_HZ.iter().enumerate() {
        let omega = TwoSines::omega(c);
        let h_c = column(&continuous_inverse(&runs[0].0, omega), c);
        let mut h_w = Vec::new();
        for ((setup, l), ts) in runs.iter().zip(tss) {
            let h = learned_column(&l.w, c, omega, ts);
            let hd = column(&sampled_inverse(&composition(setup), omega), c);
            let err = rel_err(&h, &hd);
            assert!(
                err <= 1e-9,
                "{} Hz, ts {ts:e}: learned vs H*_d rel err {err:e}",
                hz
            );
            h_w.push(h);
        }
        let gaps: Vec<f64> = h_w.iter().map(|h| rel_err(h, &h_c)).collect();
        let comb =
            |a: [f64; 3]| [0, 1].map(|i| h_w[0][i] * a[0] + h_w[1][i] * a[1] + h_w[2][i] * a[2]);
        let r2 = rel_err(&comb([0.0, -1.0, 2.0]), &h_c);
        let r3 = rel_err(&comb([1.0 / 3.0, -2.0, 8.0 / 3.0]), &h_c);
        eprintln!(
            "{} Hz: gap to H* {gaps:?}, halving ratios {:.4} {:.4}; 2-point extrapolation {r2:e}, 3-point {r3:e}",
            hz,
            gaps[0] / gaps[1],
            gaps[1] / gaps[2],
        );
        assert!(
            gaps[0] > 0.01,
            "{} Hz: the 1 kHz gap {:e} is resolved",
            hz,
            gaps[0]
        );
        for k in 0..2 {
            let ratio = gaps[k] / gaps[k + 1];
            assert!(
                (ratio - 2.0).abs() <= 0.25,
                "{} Hz: gap ratio {ratio} at ts {:e} -> {:e} (gaps {gaps:?})",
                hz,
                tss[k],
                tss[k + 1]
            );
        }
        assert!(
            r3 <= RICHARDSON_TOL[c],
            "{} Hz: extrapolated to ts = 0, rel err to H* {r3:e} > {:e} (gaps {gaps:?})",
            hz,
            RICHARDSON_TOL[c]
        );
        if c == 0 {
            for (k, (&g, (want, half))) in gaps.iter().zip(GAPS_3HZ_PERCENT).enumerate() {
                assert!(
                    (100.0 * g - want).abs() <= half,
                    "3 Hz, ts {:e}: gap {} % is not the README's {want} %",
                    tss[k],
                    100.0 * g
                );
            }
        }
    }
}

/// Bound on the three-point extrapolation's relative error per excitation frequency (3, 7 Hz).
const RICHARDSON_TOL: [f64; 2] = [1e-5, 5e-5];
/// README: the gap at 3 Hz for 1 / 2 / 4 kHz in %, with half a unit of its last printed digit.
const GAPS_3HZ_PERCENT: [(f64, f64); 3] = [(2.0, 0.05), (0.91, 0.005), (0.44, 0.005)];
