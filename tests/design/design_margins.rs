//! Loop-at-a-time margins of the LQG loop (`design::LoopMargins`): the broken loop closes to
//! the poles of (12), it is the Schur complement `1 + l_i = det(I + L) / det(I + L_rr)` of the
//! MIMO loop computed from `K_y(jω)` and `Gu(jω)` directly, a finite gain margin flips the
//! stability of the MIMO loop scaled in that channel, and a SISO DSS has equal input and
//! output margins.

use dss_nn::design::{BreakPoint, ClosedLoop, DssPlant, LoopMargins, LqgDesign, broken_loop};
use dss_nn::lti::FeedbackSign;
use dss_nn::lti::StateSpace;
use dss_nn::lti::closed_loop_poles;
use dss_nn::model::QmParams;
use nalgebra::{Complex, DMatrix};

use super::design_qm::same_poles;

fn design() -> (DssPlant, LqgDesign, ClosedLoop) {
    let b = QmParams::default().blocks().unwrap();
    let plant = DssPlant::new(b.g0, b.g1, b.g2).unwrap();
    let d = LqgDesign::new(&plant, &Default::default()).unwrap();
    let cl = ClosedLoop::new(&d).unwrap();
    (plant, d, cl)
}

const POINTS: [BreakPoint; 2] = [BreakPoint::Input, BreakPoint::Output];

/// Closing `l_i` again with unit negative feedback gives the poles of (12) without those of
/// `G1` (its states are driven by `d` only), to 1e-6 relative.
#[test]
fn closing_a_broken_loop_gives_the_poles_of_12() {
    let (plant, d, cl) = design();
    let g1 = plant.g1().poles().unwrap();
    for point in POINTS {
        for ch in 0..2 {
            let l = broken_loop(&plant, &d, point, ch).unwrap();
            assert_eq!((l.n_inputs(), l.n_outputs()), (1, 1));
            let mut poles = closed_loop_poles(&l).unwrap();
            poles.extend_from_slice(&g1);
            same_poles(cl.poles(), &poles, 1e-6).unwrap_or_else(|e| panic!("{point} {ch}: {e}"));
        }
    }
}

fn det2(m: &DMatrix<Complex<f64>>) -> Complex<f64> {
    m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)]
}

/// `1 + l_i(jω) = det(I + L(jω)) / (1 + L_rr(jω))` with `L = K_y Gu` or `Gu K_y` multiplied
/// out from the two blocks' frequency responses, to 1e-9 relative.
#[test]
fn broken_loop_is_the_schur_complement_of_the_mimo_loop() {
    let (plant, d, _) = design();
    let omega = [0.3, 2.0, 12.0, 60.0, 435.0, 3000.0];
    let ky = d.k_y().freq_response(&omega).unwrap();
    let gu = plant.gu().unwrap().freq_response(&omega).unwrap();
    let eye = DMatrix::<Complex<f64>>::identity(2, 2);
    for point in POINTS {
        for ch in 0..2 {
            let l = broken_loop(&plant, &d, point, ch).unwrap();
            let li = l.freq_response(&omega).unwrap();
            for k in 0..omega.len() {
                let big = match point {
                    BreakPoint::Input => &ky[k] * &gu[k],
                    BreakPoint::Output => &gu[k] * &ky[k],
                };
                let r = 1 - ch;
                let want = det2(&(&eye + &big)) / (big[(r, r)] + 1.0);
                let got = li[k][(0, 0)] + 1.0;
                assert!(
                    (got - want).norm() < 1e-9 * want.norm(),
                    "{point} {ch} at {} rad/s: {got} vs {want}",
                    omega[k]
                );
            }
        }
    }
}

/// Scaling channel `i` of the MIMO loop by `g`: with a finite gain margin of `l_i`, stable for
/// `g = GM (1 ∓ 1e-6)` inside it and unstable just beyond; with an infinite one (no phase
/// crossover: the paper's loop), stable for every `g` from 1e-3 to 1e3.
#[test]
fn gain_margins_bound_the_stability_of_the_mimo_loop() {
    let (plant, d, _) = design();
    let m = LoopMargins::new(&plant, &d).unwrap();
    let gu = plant.gu().unwrap();
    let ky = d.k_y();
    let eye = StateSpace::gain(DMatrix::identity(2, 2), gu.time()).unwrap();
    for (point, ch, mm) in m.iter() {
        assert!(
            mm.phase_margin_deg.is_finite() && mm.phase_margin_deg > 0.0,
            "{point} {ch}: {mm:?}"
        );
        assert!(
            mm.delay_margin > 0.0 && mm.disk.alpha > 0.0,
            "{point} {ch}: {mm:?}"
        );
        let stable = |g: f64| {
            let mut s = DMatrix::identity(2, 2);
            s[(ch, ch)] = g;
            let s = StateSpace::gain(s, gu.time()).unwrap();
            let l = match point {
                BreakPoint::Input => s.series(&gu).unwrap().series(&ky).unwrap(),
                BreakPoint::Output => ky.series(&gu).unwrap().series(&s).unwrap(),
            };
            let cl = l.feedback(&eye, FeedbackSign::Negative).unwrap();
            cl.poles().unwrap().iter().all(|p| p.re < 0.0)
        };
        let g = mm.gain_margin;
        if g.is_finite() {
            let (inside, outside) = if g > 1.0 {
                (1.0 - 1e-6, 1.0 + 1e-6)
            } else {
                (1.0 + 1e-6, 1.0 - 1e-6)
            };
            assert!(stable(g * inside), "{point} {ch}: unstable inside GM {g}");
            assert!(!stable(g * outside), "{point} {ch}: stable beyond GM {g}");
        } else {
            assert!(mm.phase_crossovers.is_empty());
            for g in [1e-3, 0.03, 0.3, 3.0, 30.0, 1e3] {
                assert!(
                    stable(g),
                    "{point} {ch}: infinite GM but unstable at gain {g}"
                );
            }
        }
    }
}

/// For a SISO DSS `K_y Gu = Gu K_y`: the input and output margins agree.
#[test]
fn siso_input_and_output_margins_agree() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/msd.toml");
    let sc = dss_nn::scenario::Scenario::load(path.as_ref()).unwrap();
    let setup = dss_nn::sim::Setup::new(&sc).unwrap();
    let m = LoopMargins::new(setup.plant(), setup.design()).unwrap();
    assert_eq!((m.input.len(), m.output.len()), (1, 1));
    let (a, b) = (&m.input[0], &m.output[0]);
    assert_eq!(a.gain_crossovers.len(), b.gain_crossovers.len());
    let close = |x: f64, y: f64| x == y || (x - y).abs() < 1e-9 * x.abs();
    assert!(close(a.phase_margin_deg, b.phase_margin_deg), "{a:?} {b:?}");
    assert!(close(a.gain_margin, b.gain_margin), "{a:?} {b:?}");
    assert!(close(a.delay_margin, b.delay_margin), "{a:?} {b:?}");
    assert!(close(a.disk.alpha, b.disk.alpha), "{a:?} {b:?}");
}

/// `design.json`'s `margins`: one object per break point and channel whose values are the
/// margins in Hz / dB / s, the paper's infinite gain margins as `null`, and the summary names
/// every channel.
#[test]
fn margins_json_and_summary() {
    let (plant, d, _) = design();
    let m = LoopMargins::new(&plant, &d).unwrap();
    let v = dss_nn::sim::files::margins_json(&m).unwrap();
    assert!(v["note"].as_str().unwrap().contains("null = infinite"));
    let two_pi = 2.0 * std::f64::consts::PI;
    for (key, list) in [("input_u", &m.input), ("output_y", &m.output)] {
        let arr = v[key].as_array().unwrap();
        assert_eq!(arr.len(), list.len());
        for (e, mm) in arr.iter().zip(list) {
            assert!(mm.gain_margin.is_infinite());
            assert!(e["gain_margin_db"].is_null() && e["gain_margin_freq_hz"].is_null());
            assert_eq!(e["phase_margin_deg"].as_f64().unwrap(), mm.phase_margin_deg);
            let f = e["phase_margin_freq_hz"].as_f64().unwrap();
            assert!((f * two_pi - mm.phase_margin_omega.unwrap()).abs() < 1e-12 * f * two_pi);
            assert_eq!(e["delay_margin_s"].as_f64().unwrap(), mm.delay_margin);
            assert_eq!(e["disk_margin_alpha"].as_f64().unwrap(), mm.disk.alpha);
            let range = e["disk_gain_range"].as_array().unwrap();
            assert_eq!(range[0].as_f64().unwrap(), mm.disk.gain_range[0]);
            assert_eq!(range[1].as_f64().unwrap(), mm.disk.gain_range[1]);
            assert_eq!(e["disk_phase_deg"].as_f64().unwrap(), mm.disk.phase_deg);
        }
    }
    let s = dss_nn::sim::files::margins_summary(&m);
    for line in [
        "input u channel 1",
        "input u channel 2",
        "output y channel 1",
        "output y channel 2",
    ] {
        assert!(s.contains(line), "{s}");
    }
    assert!(s.contains("GM inf"), "{s}");
}

/// The sampled loop of the rig (README, "Reproducing the paper"): `K_y` and `Gu` behind a
/// 2 ms first-order valve lag, both ZOH-discretized at 1 ms, with one sample of I/O delay.
/// It stays stable and keeps more than 100° of phase margin in every channel (the continuous
/// design has 141-145°): delay, ZOH and lag cost about 7° at the 5 Hz crossover.
///
/// The values the README quotes are asserted to the digits it prints (half a unit of the
/// last digit): phase margins 134.0° / 138.2°, delay margins 74.8 / 81.1 ms (75 / 81
/// samples), disk margin α 1.73 -> 1.25 (`u1`) and 1.72 -> 1.20 (`u2`), its phase
/// ±81.7° -> ±63.9° (`u1`).
#[test]
fn sampled_loop_with_delay_and_valve_lag_keeps_its_margins() {
    use dss_nn::lti::Discretization;
    use dss_nn::lti::TimeBase;
    use dss_nn::lti::margins;
    let (plant, d, _) = design();
    let ts = 1e-3;
    let lag = StateSpace::new(
        DMatrix::identity(2, 2) * (-1.0 / 2e-3),
        DMatrix::identity(2, 2) * (1.0 / 2e-3),
        DMatrix::identity(2, 2),
        DMatrix::zeros(2, 2),
        TimeBase::Continuous,
    )
    .unwrap();
    let gu = lag.series(&plant.gu().unwrap()).unwrap();
    let gu = gu.c2d(ts, Discretization::Zoh).unwrap();
    let ky = d.k_y().c2d(ts, Discretization::Zoh).unwrap();
    let delay = StateSpace::new(
        DMatrix::zeros(2, 2),
        DMatrix::identity(2, 2),
        DMatrix::identity(2, 2),
        DMatrix::zeros(2, 2),
        TimeBase::Discrete { ts },
    )
    .unwrap();
    let l = delay.series(&gu).unwrap().series(&ky).unwrap();
    let cont = LoopMargins::new(&plant, &d).unwrap();
    for ch in 0..2 {
        let mut e = DMatrix::identity(2, 2);
        e[(ch, ch)] = 0.0;
        let e = StateSpace::gain(e, l.time()).unwrap();
        let li = l
            .feedback(&e, FeedbackSign::Negative)
            .unwrap()
            .select_inputs(&[ch])
            .unwrap()
            .select_outputs(&[ch])
            .unwrap();
        let m = margins(&li).unwrap();
        let c = &cont.input[ch];
        println!(
            "sampled input channel {}: PM {:.2} deg at {:.3} Hz (continuous {:.2}), delay margin {:.2} ms = {:.1} samples, disk alpha {:.3} phase {:.1} deg",
            ch + 1,
            m.phase_margin_deg,
            m.phase_margin_omega.unwrap() / (2.0 * std::f64::consts::PI),
            c.phase_margin_deg,
            m.delay_margin * 1e3,
            m.delay_margin_samples().unwrap(),
            m.disk.alpha,
            m.disk.phase_deg
        );
        assert!(m.phase_margin_deg > 100.0, "{m:?}");
        assert!(m.phase_margin_deg < c.phase_margin_deg, "{m:?}");
        assert!(m.delay_margin > 0.05, "{m:?}");
        let q = &QUOTED[ch];
        let near = |what: &str, got: f64, want: f64, half_unit: f64| {
            assert!(
                (got - want).abs() <= half_unit,
                "channel {}: {what} {got} is not the README's {want} (±{half_unit})",
                ch + 1
            );
        };
        near("PM (deg)", m.phase_margin_deg, q.pm_deg, 0.05);
        near("delay margin (ms)", m.delay_margin * 1e3, q.dm_ms, 0.05);
        let samples = m.delay_margin_samples().unwrap().round();
        near("delay margin (samples)", samples, q.dm_samples, 0.0);
        near("sampled disk alpha", m.disk.alpha, q.alpha, 0.005);
        near("continuous disk alpha", c.disk.alpha, q.alpha_cont, 0.005);
        if let Some((cont, sampled)) = q.disk_phase_deg {
            near("continuous disk phase (deg)", c.disk.phase_deg, cont, 0.05);
            near("sampled disk phase (deg)", m.disk.phase_deg, sampled, 0.05);
        }
    }
}

/// README, "Reproducing the paper": the sampled loop's margins per input channel.
struct Quoted {
    pm_deg: f64,
    dm_ms: f64,
    dm_samples: f64,
    alpha_cont: f64,
    alpha: f64,
    /// (continuous, sampled) phase of the disk margin, quoted for `u1` only
    disk_phase_deg: Option<(f64, f64)>,
}

const QUOTED: [Quoted; 2] = [
    Quoted {
        pm_deg: 134.0,
        dm_ms: 74.8,
        dm_samples: 75.0,
        alpha_cont: 1.73,
        alpha: 1.25,
        disk_phase_deg: Some((81.7, 63.9)),
    },
    Quoted {
        pm_deg: 138.2,
        dm_ms: 81.1,
        dm_samples: 81.0,
        alpha_cont: 1.72,
        alpha: 1.20,
        disk_phase_deg: None,
    },
];
