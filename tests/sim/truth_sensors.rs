//! The sensor model (`truth::sensor`): noise given as a band-limited white-noise power
//! (`σ = sqrt(P / ts)`, the vRTHS benchmark's way) or as `σ`, the LVDT's A/D span, the
//! [`Converter`], and the unchanged draw sequence of the existing `*_noise_std` keys.
//!
//! Expected values: the documented formula replayed with the same generator
//! (`StdRng::seed_from_u64`, `StandardNormal`), the benchmark's numbers (`6.25e-14 m²·s` at
//! 4096 Hz is `σ = 1.6e-5 m`), and sample statistics within 3 standard errors.

use dss_nn::truth::{Converter, SensorConfig, SensorModel};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

const TS: f64 = 1.0 / 4096.0;

/// Sample standard deviation (N - 1) of `n` LVDT and load-cell readings of zero.
fn sample_stds(m: &mut SensorModel, n: usize) -> (f64, f64) {
    let (mut z, mut f) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let (a, b) = m.measure_one(0.0, 0.0);
        z.push(a);
        f.push(b);
    }
    let std = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    (std(&z), std(&f))
}

#[test]
fn sensor_sigma_from_noise_power() {
    let cfg = SensorConfig {
        seed: 5,
        lvdt_noise_power: 6.25e-14,
        load_cell_noise_power: 1.16e-3,
        ..Default::default()
    };
    assert_eq!(cfg.validate(), Ok(()));
    let mut m = SensorModel::new(&cfg, TS);
    // the benchmark's sigma = sqrt(power / ts): 1.6e-5 m and 2.1798 N
    assert!(
        (m.lvdt_std() - 1.6e-5).abs() < 1e-12 * 1.6e-5,
        "{}",
        m.lvdt_std()
    );
    assert!((m.load_cell_std() - (1.16e-3f64 * 4096.0).sqrt()).abs() < 1e-15);
    assert!((m.load_cell_std() - 2.1798).abs() < 1e-4);
    assert_eq!(cfg.lvdt_std(TS), m.lvdt_std());
    // the sample standard deviation of n draws has a standard error sigma / sqrt(2 (n - 1))
    let n = 20_000;
    let (sz, sf) = sample_stds(&mut m, n);
    let se = (2.0 * (n - 1) as f64).sqrt().recip();
    for (got, sigma, what) in [
        (sz, m.lvdt_std(), "lvdt"),
        (sf, m.load_cell_std(), "load cell"),
    ] {
        assert!(
            (got / sigma - 1.0).abs() < 3.0 * se,
            "{what}: sample std {got} vs {sigma} (3 SE = {})",
            3.0 * se * sigma
        );
    }
    // power halves the sample period's sigma by sqrt(2) when ts doubles
    let slow = SensorModel::new(&cfg, 2.0 * TS);
    assert!((slow.lvdt_std() * 2f64.sqrt() - m.lvdt_std()).abs() < 1e-20);
}

#[test]
fn sensor_power_is_the_same_noise_as_its_sigma() {
    // A power-given sensor and a std-given one with the resolved sigma draw the same values.
    let power = SensorConfig {
        seed: 9,
        lvdt_noise_power: 6.25e-14,
        load_cell_noise_power: 1.16e-3,
        ..Default::default()
    };
    let mut a = SensorModel::new(&power, TS);
    let std = SensorConfig {
        seed: 9,
        lvdt_noise_std: a.lvdt_std(),
        load_cell_noise_std: a.load_cell_std(),
        ..Default::default()
    };
    let mut b = SensorModel::new(&std, TS);
    for k in 0..100 {
        let x = k as f64 * 1e-4;
        assert_eq!(a.measure_one(x, 10.0 * x), b.measure_one(x, 10.0 * x));
    }
}

#[test]
fn sensor_std_keys_draw_the_documented_sequence() {
    // The QM path: value = q * round((x + sigma n) / q), draws z2[0], z2[1], f[0], f[1] from
    // StdRng::seed_from_u64(seed); unchanged by the new keys (absent = 0).
    let cfg = SensorConfig {
        seed: 42,
        lvdt_noise_std: 2e-6,
        load_cell_noise_std: 0.5,
        lvdt_quantum: 1e-6,
        load_cell_quantum: 0.1,
        ..Default::default()
    };
    let mut m = SensorModel::new(&cfg, 1e-3);
    let mut rng = StdRng::seed_from_u64(42);
    let q = |x: f64, step: f64| step * (x / step).round();
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        let (mut z, mut f) = ([1e-3 * t.sin(), -2e-3 * t.cos()], [30.0 * t, -4.0]);
        let want_z: Vec<f64> = z
            .iter()
            .map(|&x| {
                let n: f64 = StandardNormal.sample(&mut rng);
                q(x + 2e-6 * n, 1e-6)
            })
            .collect();
        let want_f: Vec<f64> = f
            .iter()
            .map(|&x| {
                let n: f64 = StandardNormal.sample(&mut rng);
                q(x + 0.5 * n, 0.1)
            })
            .collect();
        m.apply(&mut z, &mut f);
        assert_eq!(z.to_vec(), want_z, "z2 at k = {k}");
        assert_eq!(f.to_vec(), want_f, "f at k = {k}");
    }
    // the TOML of an existing scenario parses to the same configuration
    let parsed: SensorConfig = toml::from_str(
        "seed = 42\nlvdt_noise_std = 2e-6\nload_cell_noise_std = 0.5\nlvdt_quantum = 1e-6\nload_cell_quantum = 0.1",
    )
    .unwrap();
    assert_eq!(parsed, cfg);
}

#[test]
fn sensor_lvdt_span_saturates_then_quantizes() {
    let cfg = SensorConfig {
        lvdt_span: 1e-3,
        lvdt_quantum: 3e-4,
        ..Default::default()
    };
    let mut m = SensorModel::new(&cfg, TS);
    // 5 mm saturates at 1 mm, then rounds to the nearest multiple of 0.3 mm: 0.9 mm
    for (x, want) in [
        (5e-3, 0.9e-3),
        (-5e-3, -0.9e-3),
        (0.4e-3, 0.3e-3),
        (0.0, 0.0),
    ] {
        let (z, f) = m.measure_one(x, 1e6);
        assert!((z - want).abs() < 1e-18, "{x} -> {z}, want {want}");
        assert_eq!(f, 1e6, "the load cell has no span");
    }
    let span_only = SensorConfig {
        lvdt_span: 3.8,
        ..Default::default()
    };
    let mut m = SensorModel::new(&span_only, TS);
    assert_eq!(m.measure_one(4.0, 0.0).0, 3.8);
    assert_eq!(m.measure_one(-7.5, 0.0).0, -3.8);
    assert_eq!(m.measure_one(1.234, 0.0).0, 1.234);
    // the converter alone: saturation before rounding, 0 = off
    let c = Converter::new(3.8, 2f64.powi(-18));
    // 3.8 is no multiple of 2^-18: the saturated value is rounded too
    let top = 2f64.powi(-18) * (3.8 / 2f64.powi(-18)).round();
    assert_eq!(top, 3.799999237060547);
    assert_eq!(c.convert(10.0), top);
    assert_eq!(c.convert(1e-6), 0.0); // 1e-6 / 2^-18 = 0.26
    assert_eq!(c.convert(3e-6), 2f64.powi(-18)); // 0.79
    assert_eq!(c.convert(-3e-6), -(2f64.powi(-18)));
    assert_eq!(Converter::default().convert(-123.456), -123.456);
}

#[test]
fn sensor_refuses_noise_given_twice_and_bad_values() {
    let both_lvdt = SensorConfig {
        lvdt_noise_std: 1.6e-5,
        lvdt_noise_power: 6.25e-14,
        ..Default::default()
    };
    let e = both_lvdt.validate().unwrap_err();
    assert_eq!(e.field, "lvdt_noise_power");
    assert!(e.problem.contains("lvdt_noise_std"), "{e}");
    let both_cell = SensorConfig {
        load_cell_noise_std: 2.0,
        load_cell_noise_power: 1.16e-3,
        ..Default::default()
    };
    assert_eq!(
        both_cell.validate().unwrap_err().field,
        "load_cell_noise_power"
    );
    for (key, cfg) in [
        (
            "lvdt_noise_power",
            SensorConfig {
                lvdt_noise_power: -1.0,
                ..Default::default()
            },
        ),
        (
            "load_cell_noise_power",
            SensorConfig {
                load_cell_noise_power: f64::NAN,
                ..Default::default()
            },
        ),
        (
            "lvdt_span",
            SensorConfig {
                lvdt_span: -3.8,
                ..Default::default()
            },
        ),
    ] {
        assert_eq!(cfg.validate().unwrap_err().field, key);
    }
    // a power on one sensor and a std on the other is fine
    let mixed = SensorConfig {
        lvdt_noise_power: 6.25e-14,
        load_cell_noise_std: 2.18,
        ..Default::default()
    };
    assert_eq!(mixed.validate(), Ok(()));
    let m = SensorModel::new(&mixed, TS);
    assert_eq!(m.load_cell_std(), 2.18);
}

#[test]
fn sensor_new_keys_serialize_only_when_set() {
    // An existing scenario serializes as before (the sweep manifest hashes that JSON).
    let old = SensorConfig {
        lvdt_noise_std: 2e-6,
        lvdt_quantum: 1e-6,
        ..Default::default()
    };
    let json = serde_json::to_string(&old).unwrap();
    assert_eq!(
        json,
        r#"{"seed":1,"lvdt_noise_std":2e-6,"load_cell_noise_std":0.0,"lvdt_quantum":1e-6,"load_cell_quantum":0.0}"#
    );
    let new = SensorConfig {
        lvdt_noise_power: 6.25e-14,
        load_cell_noise_power: 1.16e-3,
        lvdt_span: 3.8,
        ..Default::default()
    };
    let back: SensorConfig = toml::from_str(&toml::to_string(&new).unwrap()).unwrap();
    assert_eq!(back, new);
}
