//! `dlqr` / `dlqe` against python-control 0.10.1 (`tools/golden/lti_dlq_golden.py` ->
//! `tests/golden/lti_dlq.json`), including a system with singular `A` (a delay chain).
//!
//! Tolerance: relative Frobenius error `≤ 1e-9` for `K`, `S`, `L`, `M`, `P`; poles
//! matched one to one within `1e-9 · max(1, |p|)`, except inside a cluster of `k` golden
//! poles within 1e-3 of each other (the delay chain's observer has a defective pole at 0),
//! where any eigensolver only determines them to about `(ε ‖A_cl‖)^(1/k)`: there the
//! tolerance is `(16 ε)^(1/k)` (`‖A_cl‖ ≈ 1`). python-control's `dlqe`
//! returns the predictor gain `L = A M`; `M` in the golden file is computed from its `P`.

use dss_nn::lti::riccati::{dlqe, dlqr};
use nalgebra::{Complex, DMatrix};
use serde_json::Value;

const REL_TOL: f64 = 1e-9;

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().expect("matrix is a list of rows");
    let nc = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().unwrap())
}

fn close(name: &str, what: &str, got: &DMatrix<f64>, want: &DMatrix<f64>) {
    assert_eq!(got.shape(), want.shape(), "{name}: {what} shape");
    let e = (got - want).norm() / want.norm();
    assert!(e <= REL_TOL, "{name}: {what} relative error {e:e}");
}

fn poles(name: &str, got: &[Complex<f64>], want: &Value) {
    let want: Vec<Complex<f64>> = want
        .as_array()
        .unwrap()
        .iter()
        .map(|p| Complex::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    assert_eq!(got.len(), want.len(), "{name}: pole count");
    let mut used = vec![false; got.len()];
    for w in &want {
        let (i, d) = got
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .map(|(i, g)| (i, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let k = want.iter().filter(|v| (*v - w).norm() <= 1e-3).count();
        let tol = if k > 1 {
            (16.0 * f64::EPSILON).powf(1.0 / k as f64)
        } else {
            REL_TOL * w.norm().max(1.0)
        };
        assert!(
            d <= tol,
            "{name}: pole {w} off by {d:e} (tolerance {tol:e})"
        );
        used[i] = true;
    }
}

#[test]
fn lti_dlq_python_control_golden() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/lti_dlq.json"
    ))
    .expect("read tests/golden/lti_dlq.json");
    let g: Value = serde_json::from_str(&text).expect("parse golden JSON");
    let cases = g["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let (a, b, cm, gm) = (mat(&c["a"]), mat(&c["b"]), mat(&c["c"]), mat(&c["g"]));
        let d = dlqr(&a, &b, &mat(&c["q"]), &mat(&c["r"])).unwrap();
        close(name, "K", &d.k, &mat(&c["k"]));
        close(name, "S", &d.s, &mat(&c["s"]));
        poles(&format!("{name} dlqr"), &d.poles, &c["lqr_poles"]);
        let e = dlqe(&a, &gm, &cm, &mat(&c["qn"]), &mat(&c["rn"])).unwrap();
        close(name, "L (python-control's dlqe gain)", &e.l, &mat(&c["l"]));
        close(name, "M", &e.m, &mat(&c["m"]));
        close(name, "P", &e.p, &mat(&c["p"]));
        poles(&format!("{name} dlqe"), &e.poles, &c["lqe_poles"]);
    }
}
