//! `CompositeCompensator::step` allocates nothing (counting global allocator), at the
//! paper size (G_yu of the 32-state closed loop, 6 displacement and 6 rate taps per channel plus the
//! bias: N = 25, 50 weights).

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use dss_nn::nn::{CompositeCompensator, NnStatus};
use dss_nn::scenario::Scenario;
use dss_nn::sim::setup::Setup;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn composite_step_does_not_allocate() {
    let sc =
        Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let cl = &setup.closed_loop;
    // the default law: velocity channels (strut-velocity model), low-passed learning signals;
    // and with the Newton factorization sliced over 3 samples
    let velocity = sc.rig.strut_velocity_model().unwrap();
    let sliced = dss_nn::nn::CompositeLaw {
        newton_slices: 3,
        ..sc.nn.composite.clone()
    };
    for law in [&sc.nn.composite, &sliced] {
        let mut comp = CompositeCompensator::with_velocity_model(
            law,
            2,
            &cl.a,
            &cl.b_u,
            &cl.c,
            1e-3,
            1e3,
            Some(&velocity),
        )
        .unwrap();
        let mut uf = [0.0; 2];
        let before = ALLOCS.load(Ordering::SeqCst);
        for k in 0..500 {
            let t = k as f64 * 1e-3;
            let d = [2e-3 * (30.0 * t).sin(), 2e-3 * (30.0 * t + 1.0).sin()];
            let y = [1e-5 * (30.0 * t).cos(), 1e-5 * (30.0 * t).sin()];
            assert_eq!(comp.step(&d, &y, &[], &mut uf), NnStatus::Ok);
        }
        assert_eq!(ALLOCS.load(Ordering::SeqCst) - before, 0);
        assert!(comp.weight_vector().norm() > 0.0, "the law did not learn");
    }
}
