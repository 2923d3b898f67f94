//! The servo-hydraulic truth's per-sample calls (`measure` with noisy, quantized sensors and
//! `advance` with RK4 substeps and the D/A converter) allocate nothing, including a refused
//! non-finite input and a limit exceedance (errors carry no heap data).

use dss_nn::model::servo_hydraulic::{ServoHydraulicParams, SpecimenParams};
use dss_nn::truth::{
    PhysicalSubstructure, SensorConfig, ServoHydraulicTruth, ServoHydraulicTruthConfig,
};

use crate::counting_alloc::allocations;

/// Run by the binary's single test, one check after another (see `main.rs`).
pub fn servo_truth_does_not_allocate() {
    let ts = 1.0 / 4096.0;
    let cfg = ServoHydraulicTruthConfig {
        substeps: 4,
        command_span: 3.8,
        command_quantum: 2f64.powi(-18),
        force_limit: 2000.0,
        ..Default::default()
    };
    let sensors = SensorConfig {
        lvdt_noise_power: 6.25e-14,
        load_cell_noise_power: 1.16e-3,
        lvdt_span: 3.8,
        lvdt_quantum: 2f64.powi(-18),
        ..Default::default()
    };
    let (p, s) = (ServoHydraulicParams::default(), SpecimenParams::default());
    let mut t = ServoHydraulicTruth::new(&cfg, &sensors, &p, &s, ts).unwrap();
    let (mut z, mut f) = ([0.0], [0.0]);
    let mut errors = 0;
    let before = allocations();
    for k in 0..5000 {
        t.measure(&mut z, &mut f);
        let u = if k == 777 {
            f64::NAN
        } else {
            2e-3 * (k as f64 * ts * 20.0).sin()
        };
        errors += usize::from(t.advance(&[u]).is_err());
        std::hint::black_box((&z, &f));
    }
    let n = allocations() - before;
    assert_eq!(
        n, 0,
        "servo-hydraulic truth: {n} allocations in 5000 samples"
    );
    assert!(
        errors > 1,
        "the NaN and the 2000 N force limit were hit ({errors} errors)"
    );
}
