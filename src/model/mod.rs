//! Model blocks: the quasi-motorcycle (QM) substructures and the DSS framework `G0, G1, G2`
//! (`qm`); component substructures, a structural model partitioned at its interface DOFs
//! (`structure`); the servo-hydraulic transfer system of the virtual RTHS benchmark
//! (`servo_hydraulic`).

pub mod qm;
pub mod servo_hydraulic;
pub mod structure;
