//! `lti::margins`: python-control `stability_margins` golden values
//! (`tools/golden/margins_golden.py` -> `tests/golden/margins.json`), closed forms (first-
//! and second-order loops, a discrete integrator with its Nyquist crossover), invariants
//! (the classic margins bound the disk margin, gain margins flip closed-loop stability,
//! realization independence) and typed errors.

use dss_nn::lti::TransferFunction;
use dss_nn::lti::{MarginError, closed_loop_poles, disk_margin, margins};
use dss_nn::lti::{StateSpace, TimeBase};
use nalgebra::DMatrix;
use serde_json::Value;

const GOLDEN: &str = include_str!("../golden/margins.json");

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let nc = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().unwrap())
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn tf(num: &[f64], den: &[f64]) -> StateSpace {
    TransferFunction::new(num, den, TimeBase::Continuous)
        .unwrap()
        .to_ss()
        .unwrap()
}

fn golden_cases() -> Vec<(String, StateSpace, Value)> {
    let g: Value = serde_json::from_str(GOLDEN).unwrap();
    g["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let time = match c["ts"].as_f64() {
                Some(ts) => TimeBase::Discrete { ts },
                None => TimeBase::Continuous,
            };
            let sys = StateSpace::new(mat(&c["a"]), mat(&c["b"]), mat(&c["c"]), mat(&c["d"]), time)
                .unwrap();
            (c["name"].as_str().unwrap().to_string(), sys, c.clone())
        })
        .collect()
}

/// Expected crossovers `(phase: [(ω, GM)], gain: [(ω, PM)])` from one list of the golden file.
type Crossings = (Vec<(f64, f64)>, Vec<(f64, f64)>);

fn expected(list: &Value, nyquist: &Value) -> Crossings {
    // python-control's polynomial method reports a phase crossover at w = 0 for a discrete
    // integrator (L(1) = inf, evaluated as a huge number): not a crossover; skipped. It omits
    // the crossover at Nyquist (L(-1) < 0), which the golden file records separately.
    let mut phase: Vec<(f64, f64)> = floats(&list["phase_crossover_w"])
        .into_iter()
        .zip(floats(&list["gain_margins"]))
        .filter(|(w, g)| !(*w == 0.0 && *g < 1e-6))
        .collect();
    if let Some(w) = nyquist["omega"].as_f64() {
        phase.push((w, nyquist["gain_margin"].as_f64().unwrap()));
    }
    let gain = floats(&list["gain_crossover_w"])
        .into_iter()
        .zip(floats(&list["phase_margins_deg"]))
        .collect();
    (phase, gain)
}

/// Every crossover matches python-control's `stability_margins(returnall=True)` to 1e-7
/// relative in frequency and gain margin and 1e-5 degrees in phase margin (its polynomial
/// method loses digits for the discrete loops: 1.5e-8 in a frequency, 1.7e-6 degrees), and the
/// same crossovers refined
/// by brentq on the exact response to 1e-11 relative in frequency, 1e-10 in gain margin and
/// 1e-9 degrees; the selected margins are python-control's; the disk margins for σ = 0, 1, -1
/// match the independent dense-grid values to 1e-9, and σ = 1 equals python-control's
/// stability margin `sm = min |1 + L|`.
#[test]
fn margins_match_python_control() {
    for (name, sys, c) in golden_cases() {
        let m = margins(&sys).unwrap();
        let nyq = &c["refined"]["nyquist_crossover"];
        for (list, tol_w, tol_gm, tol_pm) in [
            (&c["all"], 1e-7, 1e-7, 1e-5),
            (&c["refined"], 1e-11, 1e-10, 1e-9),
        ] {
            let (phase, gain) = expected(list, nyq);
            assert_eq!(m.phase_crossovers.len(), phase.len(), "{name}: {m:?}");
            for (pc, (w, g)) in m.phase_crossovers.iter().zip(&phase) {
                assert!(
                    rel(pc.omega, *w) < tol_w || (*w == 0.0 && pc.omega == 0.0),
                    "{name}: {pc:?} vs {w}"
                );
                assert!(rel(pc.gain_margin, *g) < tol_gm, "{name}: {pc:?} vs {g}");
            }
            assert_eq!(m.gain_crossovers.len(), gain.len(), "{name}: {m:?}");
            for (gc, (w, p)) in m.gain_crossovers.iter().zip(&gain) {
                assert!(rel(gc.omega, *w) < tol_w, "{name}: {gc:?} vs {w}");
                assert!(
                    (gc.phase_margin_deg - p).abs() < tol_pm,
                    "{name}: {gc:?} vs {p}"
                );
                let tau = p.to_radians().rem_euclid(2.0 * std::f64::consts::PI) / w;
                assert!(
                    rel(gc.delay_margin, tau) < 10.0 * tol_w,
                    "{name}: {gc:?} vs {tau}"
                );
            }
        }
        let sel = &c["selected"];
        match sel["gain_margin"].as_f64() {
            Some(g) => {
                assert!(
                    rel(m.gain_margin, g) < 1e-8,
                    "{name}: {} vs {g}",
                    m.gain_margin
                );
                let w = sel["phase_crossover_w"].as_f64().unwrap();
                let mw = m.gain_margin_omega.unwrap();
                assert!(rel(mw, w) < 1e-8 || (w == 0.0 && mw == 0.0), "{name}");
            }
            None => {
                assert!(
                    m.gain_margin.is_infinite() && m.gain_margin_omega.is_none(),
                    "{name}"
                );
            }
        }
        match sel["phase_margin_deg"].as_f64() {
            Some(p) => {
                assert!((m.phase_margin_deg - p).abs() < 1e-5, "{name}");
                let w = sel["gain_crossover_w"].as_f64().unwrap();
                assert!(rel(m.phase_margin_omega.unwrap(), w) < 1e-8, "{name}");
            }
            None => {
                assert!(
                    m.phase_margin_deg.is_infinite() && m.delay_margin.is_infinite(),
                    "{name}"
                );
            }
        }
        let min_tau = m
            .gain_crossovers
            .iter()
            .map(|g| g.delay_margin)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(m.delay_margin, min_tau, "{name}");
        for d in c["disk"].as_array().unwrap() {
            let sigma = d["sigma"].as_f64().unwrap();
            let alpha = d["alpha"].as_f64().unwrap();
            let dm = disk_margin(&sys, sigma).unwrap();
            assert!(
                rel(dm.alpha, alpha) < 1e-9,
                "{name} σ = {sigma}: {} vs {alpha}",
                dm.alpha
            );
            if sigma == 0.0 {
                assert!(rel(m.disk.alpha, alpha) < 1e-9, "{name}");
            }
            if !d["grid_edge"].as_bool().unwrap() {
                let w = d["omega"].as_f64().unwrap();
                assert!(
                    rel(dm.omega, w) < 1e-5,
                    "{name} σ = {sigma}: {} vs {w}",
                    dm.omega
                );
            }
        }
        if let Some(sm) = sel["stability_margin"].as_f64() {
            let dm = disk_margin(&sys, 1.0).unwrap();
            assert!(
                rel(dm.alpha, sm) < 1e-9,
                "{name}: 1/‖S‖∞ {} vs sm {sm}",
                dm.alpha
            );
        }
    }
}

/// First-order loop `k/(s + a)`, k > a: no phase crossover (infinite gain margin), one gain
/// crossover at `ω = sqrt(k² - a²)` with `PM = 180° - atan(ω/a)`; `S - 1/2 = (s + a - k) /
/// (2 (s + a + k))` peaks at `ω → ∞` with 1/2, so α = 2: gains `[0, ∞)`, phase ±90°.
#[test]
fn first_order_loop_closed_form() {
    let (k, a) = (3.0, 1.0);
    let m = margins(&tf(&[k], &[1.0, a])).unwrap();
    assert!(m.phase_crossovers.is_empty());
    assert!(m.gain_margin.is_infinite() && m.gain_margin_db().is_infinite());
    let w = (k * k - a * a).sqrt();
    let pm = 180.0 - (w / a).atan().to_degrees();
    assert!(rel(m.phase_margin_omega.unwrap(), w) < 1e-12);
    assert!((m.phase_margin_deg - pm).abs() < 1e-10);
    assert!(rel(m.delay_margin, pm.to_radians() / w) < 1e-12);
    assert!(m.delay_margin_samples().is_none());
    assert!(rel(m.disk.alpha, 2.0) < 1e-12, "{:?}", m.disk);
    assert!(m.disk.omega.is_infinite());
    assert_eq!(m.disk.gain_range[0], 0.0);
    assert!(m.disk.gain_range[1].is_infinite());
    assert!((m.disk.phase_deg - 90.0).abs() < 1e-9);
}

/// `k/(s (s + a))`: `|S - T| = |s² + as - k| / |s² + as + k|` peaks at `ω = √k` with
/// `sqrt(1 + 4k/a²)`, so `α = 2/sqrt(1 + 4k/a²)`; gain crossover `ω² = (sqrt(a⁴ + 4k²) - a²)/2`,
/// `PM = 90° - atan(ω/a)`; no phase crossover.
#[test]
fn second_order_loop_closed_form() {
    for (k, a) in [(1.0, 1.0), (4.0, 0.5), (0.2, 3.0)] {
        let m = margins(&tf(&[k], &[1.0, a, 0.0])).unwrap();
        let alpha = 2.0 / (1.0 + 4.0 * k / (a * a)).sqrt();
        assert!(
            rel(m.disk.alpha, alpha) < 1e-12,
            "k {k} a {a}: {:?}",
            m.disk
        );
        assert!(rel(m.disk.omega, k.sqrt()) < 1e-6, "{:?}", m.disk);
        let h = alpha / 2.0;
        assert!(rel(m.disk.gain_range[0], (1.0 - h) / (1.0 + h)) < 1e-12);
        assert!(rel(m.disk.gain_range[1], (1.0 + h) / (1.0 - h)) < 1e-12);
        assert!((m.disk.phase_deg - 2.0 * h.atan().to_degrees()).abs() < 1e-10);
        let w = ((a.powi(4) + 4.0 * k * k).sqrt() - a * a).sqrt() / 2f64.sqrt();
        assert!(rel(m.phase_margin_omega.unwrap(), w) < 1e-12);
        assert!((m.phase_margin_deg - (90.0 - (w / a).atan().to_degrees())).abs() < 1e-10);
        assert!(m.gain_margin.is_infinite());
    }
    // k/s: S - T = (s - k)/(s + k) is all-pass, α = 2; PM = 90° at ω = k.
    let m = margins(&tf(&[2.5], &[1.0, 0.0])).unwrap();
    assert!(rel(m.disk.alpha, 2.0) < 1e-12);
    assert!((m.phase_margin_deg - 90.0).abs() < 1e-10);
    assert!(rel(m.delay_margin, std::f64::consts::PI / 5.0) < 1e-12);
}

/// Discrete integrator `k/(z - 1)`: `|L| = k / (2 sin(θ/2))`, `∠L = -(θ/2 + 90°)` at
/// `θ = ω ts`, so the gain crossover is at `θ = 2 asin(k/2)` with `PM = 90° - θ/2`, and the
/// phase crossover is at Nyquist with `L(-1) = -k/2`: `GM = 2/k` (closed-loop pole `1 - k`).
#[test]
fn discrete_integrator_closed_form() {
    let ts = 0.01;
    for k in [0.5, 1.2] {
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, k),
            DMatrix::zeros(1, 1),
            TimeBase::Discrete { ts },
        )
        .unwrap();
        let m = margins(&sys).unwrap();
        let th = 2.0 * (k / 2.0_f64).asin();
        let pm = 90.0 - th.to_degrees() / 2.0;
        assert!(rel(m.phase_margin_omega.unwrap(), th / ts) < 1e-12, "{m:?}");
        assert!((m.phase_margin_deg - pm).abs() < 1e-10);
        assert!(rel(m.delay_margin_samples().unwrap(), pm.to_radians() / th) < 1e-12);
        assert_eq!(m.phase_crossovers.len(), 1, "{m:?}");
        assert!(rel(m.gain_margin, 2.0 / k) < 1e-12);
        assert_eq!(m.gain_margin_omega, Some(std::f64::consts::PI / ts));
    }
}

/// The disk is inside the classic margins: its gain range lies within the gain margins of
/// every phase crossover and its phase within every |PM|; scaling `L` by `GM (1 ∓ 1e-6)` at the
/// selected gain margin leaves the closed loop stable / makes it unstable; a similarity
/// transform changes nothing.
#[test]
fn invariants_on_the_golden_loops() {
    for (name, sys, _) in golden_cases() {
        let m = margins(&sys).unwrap();
        for pc in &m.phase_crossovers {
            if pc.gain_margin > 1.0 {
                assert!(
                    m.disk.gain_range[1] <= pc.gain_margin * (1.0 + 1e-12),
                    "{name}"
                );
            } else {
                assert!(
                    m.disk.gain_range[0] >= pc.gain_margin * (1.0 - 1e-12),
                    "{name}"
                );
            }
        }
        for gc in &m.gain_crossovers {
            assert!(
                m.disk.phase_deg <= gc.phase_margin_deg.abs() + 1e-9,
                "{name}"
            );
        }
        if m.gain_margin.is_finite() {
            let stable = |f: f64| {
                let (a, b, c, d) = sys.clone().into_parts();
                let l = StateSpace::new(a, b, c * f, d * f, sys.time()).unwrap();
                closed_loop_poles(&l)
                    .unwrap()
                    .iter()
                    .all(|p| match sys.time() {
                        TimeBase::Continuous => p.re < 0.0,
                        TimeBase::Discrete { .. } => p.norm() < 1.0,
                    })
            };
            let g = m.gain_margin;
            let (inside, outside) = if g > 1.0 {
                (1.0 - 1e-6, 1.0 + 1e-6)
            } else {
                (1.0 + 1e-6, 1.0 - 1e-6)
            };
            assert!(
                stable(g * inside),
                "{name}: unstable inside the gain margin {g}"
            );
            assert!(
                !stable(g * outside),
                "{name}: still stable beyond the gain margin {g}"
            );
        }
        let n = sys.n_states();
        let t = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                2.0 + i as f64
            } else {
                0.3 * ((i * 7 + j * 3) % 5) as f64 - 0.6
            }
        });
        let m2 = margins(&sys.similarity(&t).unwrap()).unwrap();
        assert_eq!(m2.gain_crossovers.len(), m.gain_crossovers.len(), "{name}");
        assert_eq!(
            m2.phase_crossovers.len(),
            m.phase_crossovers.len(),
            "{name}"
        );
        assert!(
            (m2.phase_margin_deg - m.phase_margin_deg).abs() < 1e-8
                || m.phase_margin_deg.is_infinite()
        );
        assert!(rel(m2.disk.alpha, m.disk.alpha) < 1e-9, "{name}");
    }
}

#[test]
fn typed_errors() {
    let mimo = StateSpace::gain(DMatrix::identity(2, 2), TimeBase::Continuous).unwrap();
    assert_eq!(
        margins(&mimo).unwrap_err(),
        MarginError::NotSiso {
            inputs: 2,
            outputs: 2
        }
    );
    // 1/(s - 2): closed loop s - 1 = 0, unstable.
    let err = margins(&tf(&[1.0], &[1.0, -2.0])).unwrap_err();
    assert!(
        matches!(err, MarginError::UnstableClosedLoop { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("stable closed loop"), "{err}");
    // discrete: 3/(z - 1) closes to z = -2.
    let d = StateSpace::new(
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 3.0),
        DMatrix::zeros(1, 1),
        TimeBase::Discrete { ts: 0.1 },
    )
    .unwrap();
    assert!(matches!(
        disk_margin(&d, 0.0),
        Err(MarginError::UnstableClosedLoop { .. })
    ));
    let ok = tf(&[1.0], &[1.0, 1.0]);
    for bad in [1.5, -2.0, f64::NAN] {
        assert!(matches!(
            disk_margin(&ok, bad),
            Err(MarginError::BadSkew(_))
        ));
    }
    // 1 + D = 0: the loop is ill-posed.
    let minus_one =
        StateSpace::gain(DMatrix::from_element(1, 1, -1.0), TimeBase::Continuous).unwrap();
    assert!(matches!(margins(&minus_one), Err(MarginError::Lti { .. })));
}
