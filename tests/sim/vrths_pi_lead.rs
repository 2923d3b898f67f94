//! The vRTHS baseline controller `PiLead` against closed forms: the Tustin PI's step
//! response `u[k] = kp e + ki ts (k + 1/2) e`, the lead's DC gain `k z / p` and its
//! frequency response, equal to the continuous one at the warped frequency
//! `(2/ts) tan(ω ts / 2)`; the converters (saturation and quantizer) and where they act;
//! channels, reset, bad inputs and the configuration keys.

use dss_nn::controller::{
    ControllerError, ConverterConfig, Fault, PiLead, PiLeadConfig, StepStatus,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

const TS: f64 = 1.0 / 4096.0;
const Q: f64 = 3.814697265625e-6; // 2^-18

fn no_converters() -> PiLeadConfig {
    PiLeadConfig {
        converters: None,
        ..PiLeadConfig::default()
    }
}

fn step1(c: &mut PiLead, r: f64, xm: f64) -> f64 {
    let mut u = [f64::NAN];
    assert_eq!(c.step(&[r], &[xm], &mut u), StepStatus::Ok);
    u[0]
}

#[test]
fn vrths_pi_lead_defaults_are_the_benchmark() {
    let c = PiLeadConfig::default();
    assert_eq!((c.kp, c.ki), (2.0, 95.0));
    assert_eq!(
        (c.lead_gain, c.lead_zero, c.lead_pole),
        (50.8316336027, 168.6036181018, 8570.3973394443)
    );
    let conv = c.converters.unwrap();
    assert_eq!((conv.span, conv.quantum), (3.8, Q));
    assert_eq!(conv.quantum, 2f64.powi(-18));
    // DC gain of the lead: 1 to the printed digits
    assert!(
        (c.lead_dc_gain() - 1.0).abs() < 1e-12,
        "{}",
        c.lead_dc_gain()
    );
}

#[test]
fn vrths_pi_lead_pi_step_response_is_the_tustin_closed_form() {
    // target 0 (lead output 0), measured -E: e = E from k = 0; Tustin integrator
    // I[k] = I[k-1] + ki ts/2 (e[k] + e[k-1]) gives u[k] = kp E + ki ts (k + 1/2) E
    let cfg = no_converters();
    let mut c = PiLead::new(&cfg, 1, TS).unwrap();
    let e = 1.0e-3;
    for k in 0..2000 {
        let u = step1(&mut c, 0.0, -e);
        let want = cfg.kp * e + cfg.ki * TS * (k as f64 + 0.5) * e;
        assert!(((u - want) / want).abs() < 1e-12, "k = {k}: {u} vs {want}");
    }
    assert_eq!(c.steps(), 2000);
    // with the converters, E a multiple of the quantum: e passes exactly and u is the
    // closed form quantized (within half a step, on the grid)
    let mut c = PiLead::new(&PiLeadConfig::default(), 1, TS).unwrap();
    let e = 100.0 * Q;
    for k in 0..2000 {
        let u = step1(&mut c, 0.0, -e);
        let want = cfg.kp * e + cfg.ki * TS * (k as f64 + 0.5) * e;
        assert!(
            (u - want).abs() <= 0.5 * Q * (1.0 + 1e-9),
            "k = {k}: {u} vs {want}"
        );
        assert_eq!((u / Q).fract(), 0.0, "k = {k}: {u} is not on the grid");
    }
}

#[test]
fn vrths_pi_lead_lead_dc_gain_and_frequency_response() {
    // kp = 1, ki = 0, measured 0: u = lead[target]
    let cfg = PiLeadConfig {
        kp: 1.0,
        ki: 0.0,
        ..no_converters()
    };
    let (k, z, p) = (cfg.lead_gain, cfg.lead_zero, cfg.lead_pole);
    let c = PiLead::new(&cfg, 1, TS).unwrap();
    let co = c.coefficients();
    // H(1) = (b0 + b1) / (1 + a1) = k z / p
    let dc = (co.b0 + co.b1) / (1.0 + co.a1);
    assert!(((dc - k * z / p) / dc).abs() < 1e-12, "{dc}");
    // high-frequency gain at z = -1 is k (the continuous gain at s -> inf)
    let hf = (co.b0 - co.b1) / (1.0 - co.a1);
    assert!(((hf - k) / k).abs() < 1e-12, "{hf}");
    // step response settles at the DC gain, the first sample is b0 = k (c + z)/(c + p)
    let mut c1 = c.clone();
    let first = step1(&mut c1, 1.0, 0.0);
    let cc = 2.0 / TS;
    assert!((first - k * (cc + z) / (cc + p)).abs() < 1e-12);
    let mut last = first;
    for _ in 0..100 {
        last = step1(&mut c1, 1.0, 0.0);
    }
    assert!((last - k * z / p).abs() < 1e-13, "{last}");
    // steady state to r[k] = cos(ω k ts): |H| cos(ω k ts + arg H) with H = L(jΩ) at
    // Ω = (2/ts) tan(ω ts/2); the discrete pole (c - p)/(c + p) = -0.023 decays at once
    for f_hz in [0.5, 10.0, 100.0, 1000.0, 1500.0, 2000.0] {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let big_w = 2.0 / TS * (w * TS / 2.0).tan();
        // L(jΩ) = k (z + jΩ) / (p + jΩ) = k ((z p + Ω²) + jΩ (p - z)) / (p² + Ω²)
        let den = p * p + big_w * big_w;
        let (re, im) = (k * (z * p + big_w * big_w) / den, k * big_w * (p - z) / den);
        let mut c2 = c.clone();
        for n in 0..400 {
            let u = step1(&mut c2, (w * n as f64 * TS).cos(), 0.0);
            if n >= 200 {
                let ph = w * n as f64 * TS;
                let want = re * ph.cos() - im * ph.sin();
                assert!(
                    (u - want).abs() < 1e-12 * (re.hypot(im)),
                    "{f_hz} Hz, n = {n}: {u} vs {want}"
                );
            }
        }
    }
}

#[test]
fn vrths_pi_lead_converters_clamp_and_quantize() {
    let c = ConverterConfig::default();
    let top = 996_147.0 * Q; // 3.8 / 2^-18 = 996147.2
    assert_eq!(c.apply(5.0), top);
    assert_eq!(c.apply(3.8), top);
    assert_eq!(c.apply(-1e9), -top);
    assert_eq!(c.apply(0.4 * Q), 0.0);
    assert_eq!(c.apply(0.5 * Q), Q); // half away from zero
    assert_eq!(c.apply(-0.5 * Q), -Q);
    assert_eq!(c.apply(0.6 * Q), Q);
    assert_eq!(c.apply(1e-3), 262.0 * Q); // 1e-3 / 2^-18 = 262.144
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..10_000 {
        let x: f64 = rng.random_range(-5.0..5.0);
        let y = c.apply(x);
        assert_eq!((y / Q).fract(), 0.0);
        assert!(y.abs() <= 3.8);
        assert!((y - x.clamp(-3.8, 3.8)).abs() <= 0.5 * Q);
    }
    // a target beyond the span: the lead's input, output, the error and the command all
    // saturate; the command is the top of the grid
    let mut pl = PiLead::new(&PiLeadConfig::default(), 1, TS).unwrap();
    assert_eq!(step1(&mut pl, 10.0, 0.0), top);
}

/// The documented difference equations with the converters at the four points, written out
/// independently of the crate (one channel).
struct Reference {
    cfg: PiLeadConfig,
    w: f64,
    v: f64,
    e: f64,
    integ: f64,
}

impl Reference {
    fn step(&mut self, r: f64, xm: f64) -> f64 {
        let q = |x: f64| {
            let c = self.cfg.converters.unwrap();
            c.quantum * (x.clamp(-c.span, c.span) / c.quantum).round()
        };
        let (k, z, p) = (self.cfg.lead_gain, self.cfg.lead_zero, self.cfg.lead_pole);
        let c = 2.0 / TS;
        let w = q(r);
        let v = k * (c + z) / (c + p) * w + (-k * (c - z) / (c + p)) * self.w
            - (-(c - p) / (c + p)) * self.v;
        let e = q(q(v) - xm);
        let integ = self.integ + self.cfg.ki * TS / 2.0 * (e + self.e);
        (self.w, self.v, self.e, self.integ) = (w, v, e, integ);
        q(self.cfg.kp * e + integ)
    }
}

#[test]
fn vrths_pi_lead_channels_reset_and_the_converter_points() {
    // two channels with different inputs each equal the documented equations
    let cfg = PiLeadConfig::default();
    let mut pl = PiLead::new(&cfg, 2, TS).unwrap();
    assert_eq!(pl.n_channels(), 2);
    let mut refs = [0, 1].map(|_| Reference {
        cfg,
        w: 0.0,
        v: 0.0,
        e: 0.0,
        integ: 0.0,
    });
    let mut rng = StdRng::seed_from_u64(5);
    let inputs: Vec<[f64; 4]> = (0..3000)
        .map(|_| {
            [
                rng.random_range(-4e-3..4e-3),
                rng.random_range(-4e-3..4e-3),
                rng.random_range(-5.0..5.0), // beyond the span at times
                rng.random_range(-5.0..5.0),
            ]
        })
        .collect();
    let mut first = Vec::new();
    for [r0, x0, r1, x1] in &inputs {
        let mut u = [0.0; 2];
        assert!(pl.step(&[*r0, *r1], &[*x0, *x1], &mut u).is_ok());
        assert_eq!(u[0].to_bits(), refs[0].step(*r0, *x0).to_bits());
        assert_eq!(u[1].to_bits(), refs[1].step(*r1, *x1).to_bits());
        first.push(u);
    }
    // reset: the same inputs give the same outputs, bit for bit
    pl.reset();
    assert_eq!(pl.steps(), 0);
    for ([r0, x0, r1, x1], want) in inputs.iter().zip(&first) {
        let mut u = [0.0; 2];
        assert!(pl.step(&[*r0, *r1], &[*x0, *x1], &mut u).is_ok());
        assert_eq!(u.map(f64::to_bits), want.map(f64::to_bits));
    }
}

#[test]
fn vrths_pi_lead_bad_inputs_hold_the_last_output() {
    let mut pl = PiLead::new(&no_converters(), 2, TS).unwrap();
    let mut u = [0.0; 2];
    assert!(pl.step(&[1e-3, 2e-3], &[0.0, 0.0], &mut u).is_ok());
    let last = u;
    let mut v = [7.0; 2];
    assert_eq!(
        pl.step(&[1e-3, f64::NAN], &[0.0, 0.0], &mut v),
        StepStatus::NonFiniteInput {
            signal: "target",
            index: 1
        }
    );
    assert_eq!(v, last);
    assert_eq!(
        pl.step(&[1e-3, 0.0], &[f64::INFINITY, 0.0], &mut v),
        StepStatus::NonFiniteInput {
            signal: "measured",
            index: 0
        }
    );
    assert_eq!(pl.steps(), 1);
    let mut w = [7.0; 3];
    assert_eq!(
        pl.step(&[0.0; 2], &[0.0; 2], &mut w),
        StepStatus::LengthMismatch {
            what: "u",
            expected: 2,
            got: 3
        }
    );
    assert_eq!(w, [7.0; 3]);
    assert_eq!(
        pl.step(&[0.0; 1], &[0.0; 2], &mut v),
        StepStatus::LengthMismatch {
            what: "target",
            expected: 2,
            got: 1
        }
    );
    // overflow without converters: the last output is held, the state did not advance
    let mut c = PiLead::new(&no_converters(), 1, TS).unwrap();
    let mut u = [0.0];
    assert!(c.step(&[1e-3], &[0.0], &mut u).is_ok());
    let held = u[0];
    assert_eq!(
        c.step(&[f64::MAX], &[0.0], &mut u),
        StepStatus::Diverged {
            fault: Fault::NonFiniteControl
        }
    );
    assert_eq!((u[0], c.steps()), (held, 1));
}

#[test]
fn vrths_pi_lead_config_keys() {
    let parse = |s: &str| toml::from_str::<PiLeadConfig>(s);
    assert_eq!(parse("").unwrap(), PiLeadConfig::default());
    let c = parse("kp = 3.0\nconverters = false").unwrap();
    assert_eq!((c.kp, c.ki, c.converters), (3.0, 95.0, None));
    assert_eq!(parse("converters = true").unwrap(), PiLeadConfig::default());
    let c = parse("converters = { span = 10.0 }")
        .unwrap()
        .converters
        .unwrap();
    assert_eq!((c.span, c.quantum), (10.0, Q));
    let c = parse("converters = { span = 3.8, quantum = 3.814697265625e-6 }").unwrap();
    assert_eq!(c, PiLeadConfig::default());
    let e = parse("kd = 1.0").unwrap_err().to_string();
    assert!(e.contains("kd"), "{e}");
    let e = parse("converters = { spam = 1.0 }")
        .unwrap_err()
        .to_string();
    assert!(e.contains("spam"), "{e}");
    assert!(parse("converters = 1.0").is_err());
    // round trip through TOML, with and without converters
    for c in [PiLeadConfig::default(), no_converters()] {
        assert_eq!(parse(&toml::to_string(&c).unwrap()).unwrap(), c);
    }
    // validation names the key
    let field = |s: &str| parse(s).unwrap().validate().unwrap_err().field;
    assert_eq!(field("kp = -1.0"), "pi_lead.kp");
    assert_eq!(field("ki = nan"), "pi_lead.ki");
    assert_eq!(field("kp = 0.0\nki = 0.0"), "pi_lead.kp");
    assert_eq!(field("lead_gain = 0.0"), "pi_lead.lead_gain");
    assert_eq!(field("lead_zero = -1.0"), "pi_lead.lead_zero");
    assert_eq!(field("lead_pole = inf"), "pi_lead.lead_pole");
    assert_eq!(
        field("converters = { span = 0.0 }"),
        "pi_lead.converters.span"
    );
    assert_eq!(
        field("converters = { quantum = -1.0 }"),
        "pi_lead.converters.quantum"
    );
    assert_eq!(
        field("converters = { span = 1e-6, quantum = 1e-5 }"),
        "pi_lead.converters.quantum"
    );
    // the constructor validates, and checks the sample time and the channels
    let bad = PiLeadConfig {
        kp: -2.0,
        ..PiLeadConfig::default()
    };
    match PiLead::new(&bad, 1, TS) {
        Err(ControllerError::Config(e)) => assert_eq!(e.field, "pi_lead.kp"),
        other => panic!("{other:?}"),
    }
    for ts in [0.0, -1.0, f64::NAN] {
        match PiLead::new(&PiLeadConfig::default(), 1, ts) {
            Err(ControllerError::Config(e)) => assert_eq!(e.field, "sample_time"),
            other => panic!("{other:?}"),
        }
    }
    assert!(matches!(
        PiLead::new(&PiLeadConfig::default(), 0, TS),
        Err(ControllerError::Parts {
            kind: "pi-lead",
            ..
        })
    ));
    let pl = PiLead::new(&PiLeadConfig::default(), 1, TS).unwrap();
    assert_eq!(pl.ts(), TS);
    assert_eq!(pl.converter(), Some(&ConverterConfig::default()));
}
