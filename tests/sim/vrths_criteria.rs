//! The vRTHS criteria J1-J9 (`sim::criteria`) on signals with known answers: pure delays
//! (J1 = k ts), scaled copies (J2 = J3 = 100 |1 - a|), an added sine (the σ ratio of two
//! sines over whole periods), hand-computed tiny series, the rounding and the errors; the
//! streaming accumulator against the slice version on long random signals.

use dss_nn::sim::criteria::{COLUMNS, Criteria, CriteriaAccumulator, CriteriaError};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

const TS: f64 = 1.0 / 4096.0;

/// AR(1) noise `y[k] = phi y[k-1] + w[k]`, `w` standard normal, plus `offset`.
fn ar1(n: usize, phi: f64, offset: f64, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut y = 0.0;
    (0..n)
        .map(|_| {
            let w: f64 = StandardNormal.sample(&mut rng);
            y = phi * y + w;
            y + offset
        })
        .collect()
}

/// The criteria through the accumulator.
fn streamed(
    ts: f64,
    x_m: &[f64],
    y_n: &[&[f64]],
    x_r: &[&[f64]],
) -> Result<Criteria, CriteriaError> {
    let mut acc = CriteriaAccumulator::new(ts, y_n.len())?;
    let (mut y, mut r) = (vec![0.0; y_n.len()], vec![0.0; x_r.len()]);
    for k in 0..x_m.len() {
        for i in 0..y_n.len() {
            y[i] = y_n[i][k];
            r[i] = x_r[i][k];
        }
        acc.push(x_m[k], &y, &r);
    }
    acc.finish_exact()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn vrths_criteria_pure_delay_gives_j1_k_samples() {
    let n = 8192;
    let y = ar1(n, 0.9, 0.0, 1);
    for k in [0usize, 1, 7, 19, 48, 49] {
        // x_m[i] = y[i - k], zero before
        let x_m: Vec<f64> = (0..n)
            .map(|i| if i >= k { y[i - k] } else { 0.0 })
            .collect();
        for c in [
            Criteria::from_series_exact(TS, &x_m, &[&y], &[&y]).unwrap(),
            streamed(TS, &x_m, &[&y], &[&y]).unwrap(),
        ] {
            assert_eq!(c.j1_shift, k, "delay {k}");
            assert_eq!(c.j1_ms, k as f64 * TS * 1e3);
        }
        let rounded = Criteria::from_series(TS, &x_m, &[&y], &[&y]).unwrap();
        assert_eq!(rounded.j1_ms, (k as f64 * TS * 1e4).round() / 10.0);
    }
    // the benchmark's published J1 = 4.6 ms is 19 samples at 4096 Hz
    let x_m: Vec<f64> = (0..n)
        .map(|i| if i >= 19 { y[i - 19] } else { 0.0 })
        .collect();
    assert_eq!(
        Criteria::from_series(TS, &x_m, &[&y], &[&y]).unwrap().j1_ms,
        4.6
    );
}

#[test]
fn vrths_criteria_scaled_copy_gives_j2_j3() {
    let n = 5000;
    let y = ar1(n, 0.95, 0.0, 2);
    for a in [0.5, 0.9, 1.1, 2.0, 0.999] {
        let x_m: Vec<f64> = y.iter().map(|v| a * v).collect();
        for c in [
            Criteria::from_series_exact(TS, &x_m, &[&y], &[&y]).unwrap(),
            streamed(TS, &x_m, &[&y], &[&y]).unwrap(),
        ] {
            let want = 100.0 * (1.0 - a).abs();
            assert_eq!(c.j1_shift, 0);
            for (name, v) in [("J2", c.j2), ("J3", c.j3), ("J4", c.j4), ("J5", c.j5)] {
                assert!(rel(v, want) < 1e-12, "a = {a}: {name} = {v}, want {want}");
            }
            assert_eq!((c.j6, c.j7, c.j8, c.j9), (None, None, None, None));
        }
    }
}

#[test]
fn vrths_criteria_added_sine_gives_the_sigma_ratio() {
    // over whole periods Σ sin² = N/2 and Σ sin = 0: σ(A sin)/σ(B sin) = A/B; periods
    // divisible by 4 sample the peaks, so the peak ratio is A/B as well
    let n = 4096;
    let (amp_y, amp_e) = (2.5e-3, 1.0e-4);
    let w = |period: f64, k: usize| (2.0 * std::f64::consts::PI * k as f64 / period).sin();
    let y: Vec<f64> = (0..n).map(|k| amp_y * w(512.0, k)).collect();
    let x_m: Vec<f64> = (0..n).map(|k| y[k] + amp_e * w(64.0, k)).collect();
    let want = 100.0 * amp_e / amp_y;
    for c in [
        Criteria::from_series_exact(TS, &x_m, &[&y], &[&y]).unwrap(),
        streamed(TS, &x_m, &[&y], &[&y]).unwrap(),
    ] {
        assert!(rel(c.j2, want) < 1e-12, "J2 = {}, want {want}", c.j2);
        assert!(rel(c.j3, want) < 1e-12, "J3 = {}, want {want}", c.j3);
        assert_eq!(c.j1_shift, 0);
    }
}

/// Tiny series of three floors with criteria computed by hand (see the comments).
fn tiny() -> ([f64; 4], [[f64; 4]; 3], [[f64; 4]; 3]) {
    let x_m = [1.5, -1.0, 1.0, -1.5];
    let y_n = [
        [1.0, -1.0, 2.0, 0.0],
        [0.0, 2.0, 1.0, 2.0],
        [2.0, 0.0, 0.0, 0.0],
    ];
    let x_r = [
        [1.0, -1.0, 1.0, -1.0],
        [0.0, 2.0, 0.0, 2.0],
        [3.0, 0.0, 0.0, 1.0],
    ];
    (x_m, y_n, x_r)
}

#[test]
fn vrths_criteria_tiny_series_by_hand() {
    let (x_m, y_n, x_r) = tiny();
    let y: Vec<&[f64]> = y_n.iter().map(|s| &s[..]).collect();
    let r: Vec<&[f64]> = x_r.iter().map(|s| &s[..]).collect();
    // J2: e = x_m - y_n1 = [.5, 0, -1, -1.5], Σ(e - ē)² = 2.5; Σ(y_n1 - ȳ)² = 5
    // J3: max|e| = 1.5, max|y_n1| = 2
    // J4: e = x_m - x_r1 = [.5, 0, 0, -.5], Σ = .5; x_r1: Σ = 4. J5: .5 / 1
    // J6: e = [0, 0, 1, 0], Σ = .75; x_r2: Σ = 4. J8: 1 / 2
    // J7: e = [-1, 0, 0, -1], Σ = 1; x_r3: Σ = 6. J9: 1 / 3
    // J1: shift 0 has ρ = 4.5/sqrt(6.5 * 5) = 0.789, shift 1 ρ < 0, shift 2 (two samples,
    // both decreasing) ρ = 1: the shifts 0..=N-2 of a short series
    let want = [
        (100.0 * (2.5f64 / 5.0).sqrt(), "J2"),
        (75.0, "J3"),
        (100.0 * (0.5f64 / 4.0).sqrt(), "J4"),
        (50.0, "J5"),
        (100.0 * (0.75f64 / 4.0).sqrt(), "J6"),
        (100.0 * (1.0f64 / 6.0).sqrt(), "J7"),
        (50.0, "J8"),
        (100.0 / 3.0, "J9"),
    ];
    for c in [
        Criteria::from_series_exact(TS, &x_m, &y, &r).unwrap(),
        streamed(TS, &x_m, &y, &r).unwrap(),
    ] {
        let got = [
            c.j2,
            c.j3,
            c.j4,
            c.j5,
            c.j6.unwrap(),
            c.j7.unwrap(),
            c.j8.unwrap(),
            c.j9.unwrap(),
        ];
        for (g, (w, name)) in got.into_iter().zip(want) {
            assert!(rel(g, w) < 1e-14, "{name} = {g}, want {w}");
        }
        assert_eq!(c.j1_shift, 2);
    }
    // two floors: J7, J9 absent
    let c = Criteria::from_series_exact(TS, &x_m, &y[..2], &r[..2]).unwrap();
    assert!(c.j6.is_some() && c.j8.is_some());
    assert_eq!((c.j7, c.j9), (None, None));
    let s = streamed(TS, &x_m, &y[..2], &r[..2]).unwrap();
    assert_eq!((s.j7, s.j9), (None, None));
    assert_eq!(c.values()[5..], [c.j6, None, c.j8, None]);
}

#[test]
fn vrths_criteria_rounding_is_the_published_one() {
    let c = Criteria {
        j1_shift: 49,
        j1_ms: 49.0 * TS * 1e3, // 11.962890625
        j2: 10.444_999,
        j3: 10.445_001,
        j4: 36.126,
        j5: 18.996,
        j6: Some(32.2949),
        j7: None,
        j8: Some(0.004_999),
        j9: Some(14.8),
    }
    .rounded();
    assert_eq!(c.j1_shift, 49);
    assert_eq!(c.j1_ms, 12.0);
    assert_eq!((c.j2, c.j3, c.j4), (10.44, 10.45, 36.13));
    assert_eq!(c.j5, 19.0);
    assert_eq!(
        (c.j6, c.j7, c.j8, c.j9),
        (Some(32.29), None, Some(0.0), Some(14.8))
    );
    assert_eq!(
        COLUMNS,
        ["j1_ms", "j2", "j3", "j4", "j5", "j6", "j7", "j8", "j9"]
    );
    assert_eq!(
        c.values(),
        [
            Some(12.0),
            Some(10.44),
            Some(10.45),
            Some(36.13),
            Some(19.0),
            Some(32.29),
            None,
            Some(0.0),
            Some(14.8)
        ]
    );
    // from_series rounds, from_series_exact does not
    let (x_m, y_n, x_r) = tiny();
    let y: Vec<&[f64]> = y_n.iter().map(|s| &s[..]).collect();
    let r: Vec<&[f64]> = x_r.iter().map(|s| &s[..]).collect();
    let exact = Criteria::from_series_exact(TS, &x_m, &y, &r).unwrap();
    assert_eq!(
        Criteria::from_series(TS, &x_m, &y, &r).unwrap(),
        exact.rounded()
    );
    assert_eq!(exact.rounded().j2, 70.71);
    assert_eq!(exact.rounded().j9, Some(33.33));
    assert_eq!(exact.rounded().j1_ms, 0.5); // 2 samples = 0.488 ms
}

#[test]
fn vrths_criteria_errors_name_the_problem() {
    use CriteriaError as E;
    let (x_m, y_n, x_r) = tiny();
    let y: Vec<&[f64]> = y_n.iter().map(|s| &s[..]).collect();
    let r: Vec<&[f64]> = x_r.iter().map(|s| &s[..]).collect();
    let f = |ts: f64, x: &[f64], y: &[&[f64]], r: &[&[f64]]| Criteria::from_series(ts, x, y, r);
    for ts in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(f(ts, &x_m, &y, &r), Err(E::BadSamplePeriod(_))));
        assert!(matches!(
            CriteriaAccumulator::new(ts, 3),
            Err(E::BadSamplePeriod(_))
        ));
    }
    assert_eq!(f(TS, &x_m, &[], &[]), Err(E::FloorCount { got: 0 }));
    let four = [y[0], y[1], y[2], y[0]];
    assert_eq!(f(TS, &x_m, &four, &four), Err(E::FloorCount { got: 4 }));
    assert_eq!(
        CriteriaAccumulator::new(TS, 0).unwrap_err(),
        E::FloorCount { got: 0 }
    );
    assert_eq!(
        CriteriaAccumulator::new(TS, 4).unwrap_err(),
        E::FloorCount { got: 4 }
    );
    assert_eq!(
        f(TS, &x_m, &y[..2], &r),
        Err(E::FloorMismatch { y_n: 2, x_r: 3 })
    );
    let short = [0.0, 2.0, 1.0];
    assert_eq!(
        f(TS, &x_m, &[y[0], &short, y[2]], &r),
        Err(E::LengthMismatch {
            series: "y_n2",
            expected: 4,
            got: 3
        })
    );
    assert_eq!(
        f(TS, &x_m[..1], &[&y[0][..1]], &[&r[0][..1]]),
        Err(E::TooFewSamples { got: 1, needed: 2 })
    );
    let nan_r3 = [3.0, 0.0, f64::NAN, 1.0];
    let e = f(TS, &x_m, &y, &[r[0], r[1], &nan_r3]).unwrap_err();
    assert_eq!(
        e,
        E::NonFinite {
            series: "x_r3",
            index: 2
        }
    );
    assert_eq!(e.to_string(), "criteria: x_r3[2] is not finite");
    // constant series
    let zero = [0.0; 4];
    let five = [5.0; 4];
    let zv = |criterion, series| Err(E::ZeroVariance { criterion, series });
    assert_eq!(f(TS, &five, &y, &r), zv("J1", "x_m"));
    assert_eq!(f(TS, &x_m, &[&five, y[1], y[2]], &r), zv("J1", "y_n1"));
    assert_eq!(f(TS, &x_m, &y, &[&five, r[1], r[2]]), zv("J4", "x_r1"));
    assert_eq!(f(TS, &x_m, &y, &[r[0], &zero, r[2]]), zv("J6", "x_r2"));
    assert_eq!(f(TS, &x_m, &y, &[r[0], r[1], &zero]), zv("J7", "x_r3"));
    let e = f(TS, &x_m, &y, &[r[0], &zero, r[2]]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "J6: x_r2 has zero standard deviation (constant), the criterion is undefined"
    );
    // overflow of the squares
    let huge: Vec<f64> = x_m.iter().map(|v| v * 1e200).collect();
    let huge_r: Vec<f64> = r[0].iter().map(|v| v * 1e200).collect();
    assert_eq!(
        f(TS, &huge, &[&huge_r], &[&huge_r]),
        Err(E::NonFiniteResult { criterion: "J1" })
    );
    // the same errors from the accumulator
    assert_eq!(streamed(TS, &five, &y, &r), zv("J1", "x_m"));
    assert_eq!(
        streamed(TS, &x_m, &[&five, y[1], y[2]], &r),
        zv("J1", "y_n1")
    );
    assert_eq!(
        streamed(TS, &x_m, &y, &[&five, r[1], r[2]]),
        zv("J4", "x_r1")
    );
    assert_eq!(
        streamed(TS, &x_m, &y, &[r[0], &zero, r[2]]),
        zv("J6", "x_r2")
    );
    assert_eq!(
        streamed(TS, &x_m, &y, &[r[0], r[1], &zero]),
        zv("J7", "x_r3")
    );
    assert_eq!(
        streamed(TS, &huge, &[&huge_r], &[&huge_r]),
        Err(E::NonFiniteResult { criterion: "J1" })
    );
    assert_eq!(
        streamed(TS, &x_m, &y, &[r[0], r[1], &nan_r3]),
        Err(E::NonFinite {
            series: "x_r3",
            index: 2
        })
    );
    // push problems are kept and reported by finish; later samples are ignored
    let mut acc = CriteriaAccumulator::new(TS, 2).unwrap();
    assert!(acc.is_empty());
    acc.push(1.0, &[1.0, 2.0], &[1.0, 2.0]);
    assert_eq!(acc.finish(), Err(E::TooFewSamples { got: 1, needed: 2 }));
    acc.push(1.0, &[1.0], &[1.0, 2.0]);
    acc.push(f64::NAN, &[1.0, 2.0], &[1.0, 2.0]);
    assert_eq!(acc.len(), 1);
    assert_eq!(
        acc.finish(),
        Err(E::LengthMismatch {
            series: "y_n",
            expected: 2,
            got: 1
        })
    );
    let mut acc = CriteriaAccumulator::new(TS, 1).unwrap();
    acc.push(0.0, &[0.0], &[0.0]);
    acc.push(f64::INFINITY, &[1.0], &[1.0]);
    assert_eq!(
        acc.finish(),
        Err(E::NonFinite {
            series: "x_m",
            index: 1
        })
    );
}

#[test]
fn vrths_criteria_j1_skips_shifts_with_a_constant_overlap() {
    // x_m varies only in its first 10 samples: shifts >= 10 see a constant x_m and have no
    // correlation; y_n1 = x_m, so shift 0 (ρ = 1) wins
    let n = 200;
    let x_m: Vec<f64> = (0..n)
        .map(|k| if k < 10 { (k * k) as f64 } else { 81.0 })
        .collect();
    let c = Criteria::from_series_exact(TS, &x_m, &[&x_m], &[&x_m]).unwrap();
    assert_eq!(c.j1_shift, 0);
    assert_eq!(streamed(TS, &x_m, &[&x_m], &[&x_m]).unwrap().j1_shift, 0);
    // y_n1 varies only in its last 20 samples: its overlap y_n1[0..N-j] is constant for the
    // shifts j >= 20, which are skipped; both versions find the same maximum among 0..20
    let y: Vec<f64> = (0..n)
        .map(|k| if k >= n - 20 { (k % 7) as f64 } else { 0.0 })
        .collect();
    let x: Vec<f64> = ar1(n, 0.5, 0.0, 9);
    let a = Criteria::from_series_exact(TS, &x, &[&y], &[&y]).unwrap();
    let b = streamed(TS, &x, &[&y], &[&y]).unwrap();
    assert!(a.j1_shift < 20);
    assert_eq!(a.j1_shift, b.j1_shift);
}

#[test]
fn vrths_criteria_accumulator_equals_the_slice_version() {
    // 41.18 s at 4096 Hz, three floors, means well away from zero
    let n = 168_674;
    let y1 = ar1(n, 0.999, 0.3, 11);
    let y2 = ar1(n, 0.998, -0.2, 12);
    let y3 = ar1(n, 0.997, 1.0, 13);
    let noise = ar1(n, 0.0, 0.0, 14);
    // x_m: y_n1 delayed by 19 samples, scaled, with noise; x_r: y_n plus smooth errors
    let x_m: Vec<f64> = (0..n)
        .map(|k| 0.97 * if k >= 19 { y1[k - 19] } else { 0.3 } + 0.05 * noise[k])
        .collect();
    let drift = ar1(n, 0.99, 0.0, 15);
    let r1: Vec<f64> = y1.iter().zip(&drift).map(|(a, b)| a + 0.1 * b).collect();
    let r2: Vec<f64> = y2.iter().zip(&drift).map(|(a, b)| a - 0.2 * b).collect();
    let r3: Vec<f64> = y3
        .iter()
        .zip(&drift)
        .map(|(a, b)| 1.1 * a + 0.3 * b)
        .collect();
    let (y, r) = ([&y1[..], &y2, &y3], [&r1[..], &r2, &r3]);
    let a = Criteria::from_series_exact(TS, &x_m, &y, &r).unwrap();
    let b = streamed(TS, &x_m, &y, &r).unwrap();
    assert_eq!(a.j1_shift, 19);
    assert_eq!(b.j1_shift, 19);
    for (i, (va, vb)) in a.values().iter().zip(b.values()).enumerate() {
        let (va, vb) = (va.unwrap(), vb.unwrap());
        assert!(rel(vb, va) < 1e-12, "{}: {vb} vs {va}", COLUMNS[i]);
    }
    assert_eq!(
        Criteria::from_series(TS, &x_m, &y, &r).unwrap(),
        a.rounded()
    );
}
