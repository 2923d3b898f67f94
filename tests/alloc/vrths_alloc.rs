//! `PiLead::step` and `CriteriaAccumulator::push` perform no heap allocation (counting
//! global allocator), including rejected (non-finite) inputs and pushes after an error.

use dss_nn::controller::{PiLead, PiLeadConfig};
use dss_nn::sim::criteria::CriteriaAccumulator;

use crate::counting_alloc::allocations;

/// Run by the binary's single test, one check after another (see `main.rs`).
pub fn vrths_steps_do_not_allocate() {
    let ts = 1.0 / 4096.0;
    let mut pl = PiLead::new(&PiLeadConfig::default(), 2, ts).unwrap();
    let mut acc = CriteriaAccumulator::new(ts, 3).unwrap();
    let mut u = [0.0; 2];
    let mut not_ok = 0;
    let before = allocations();
    for k in 0..20_000 {
        let t = k as f64 * ts;
        let mut r = [2e-3 * (30.0 * t).sin(), 1e-3 * (20.0 * t).cos()];
        if k % 997 == 0 {
            r[1] = f64::NAN;
        }
        let xm = [0.9 * r[0], 0.0];
        not_ok += usize::from(!pl.step(&r, &xm, &mut u).is_ok());
        acc.push(
            u[0],
            &[r[0], 2.0 * r[0], 3.0 * r[0]],
            &[r[0], 2.1 * r[0], 2.9 * r[0]],
        );
        std::hint::black_box(&u);
    }
    assert_eq!(
        allocations() - before,
        0,
        "PiLead::step / CriteriaAccumulator::push allocated"
    );
    assert_eq!(not_ok, 21);
    // the NaN targets (channel 2) never reached the accumulator; a NaN pushed stops it
    assert!(acc.finish().is_ok());
    let before = allocations();
    acc.push(f64::NAN, &[0.0; 3], &[0.0; 3]);
    acc.push(0.0, &[0.0; 3], &[0.0; 3]);
    assert_eq!(allocations() - before, 0);
    assert!(acc.finish().is_err());
}
