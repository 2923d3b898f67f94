//! The per-sample `step` of `NnCompensator`, `CompositeCompensator`, `DssController` and
//! `PiLead`, `Ats`, `CriteriaAccumulator::push`, `export::Substructure::step`, and the
//! servo-hydraulic truth's `measure`/`advance`, perform no heap allocation, measured with a counting global allocator. The allocator counts
//! the allocations of every thread of the process, so the checks run one after another in the
//! binary's only test: a second test running concurrently would be counted too.

#[path = "../common/counting_alloc.rs"]
mod counting_alloc;

mod composite_alloc;
mod nn_alloc;
mod realtime_alloc;
mod substructure_alloc;
mod truth_alloc;
mod vrths_alloc;

/// The only test of this binary (see the module doc): the checks in sequence.
#[test]
fn steps_do_not_allocate() {
    realtime_alloc::step_does_not_allocate();
    realtime_alloc::true_state_and_balanced_steps_do_not_allocate();
    nn_alloc::step_does_not_allocate();
    composite_alloc::composite_step_does_not_allocate();
    truth_alloc::servo_truth_does_not_allocate();
    vrths_alloc::vrths_steps_do_not_allocate();
    vrths_alloc::ats_step_does_not_allocate();
    vrths_alloc::guarded_inverse_steps_do_not_allocate();
    substructure_alloc::substructure_step_does_not_allocate();
}
