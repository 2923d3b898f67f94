//! `export::Substructure::step` (the RK4 numerical substructure of vRTHS case 1 with its
//! force delay line and reference structure, the exported one) performs no heap allocation,
//! including rejected (non-finite) inputs.

use std::path::Path;

use dss_nn::export::{substructure_from_export, write_export};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

use crate::counting_alloc::allocations;

/// Run by the binary's single test, one check after another (see `main.rs`).
pub fn substructure_step_does_not_allocate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::load(&root.join("configs/vrths-case1.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let dir = std::env::temp_dir().join(format!("dss-nn-alloc-{}", std::process::id()));
    write_export(&setup, &[dss_nn::controller::ControllerKind::Lqr], &dir).unwrap();
    let mut s = substructure_from_export(&dir).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let (mut out, mut target, mut reference) = (
        vec![0.0; s.n_outputs()],
        vec![0.0; s.n_target()],
        vec![0.0; s.n_reference()],
    );
    let ts = sc.sample_time;
    let mut not_ok = 0;
    let before = allocations();
    for k in 0..20_000 {
        let ag = |t: f64| [3.0 * (2.0 * std::f64::consts::PI * 2.0 * t).sin()];
        let t = k as f64 * ts;
        let mut f = [500.0 * (20.0 * t).cos()];
        if k % 4999 == 0 {
            f[0] = f64::NAN;
        }
        let r = s.step(
            &ag(t),
            &ag(t + 0.5 * ts),
            &ag(t + ts),
            &f,
            &mut out,
            &mut target,
            &mut reference,
        );
        not_ok += usize::from(r.is_err());
        std::hint::black_box(&out);
    }
    assert_eq!(allocations() - before, 0, "Substructure::step allocated");
    assert_eq!(not_ok, 5);
    assert!(out[0] != 0.0 && reference[0] != 0.0);
}
