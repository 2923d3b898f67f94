//! Model blocks: the quasi-motorcycle (QM) substructures, component substructures (a
//! structural model partitioned at its interface DOFs) and the DSS framework `G0, G1, G2`.

pub mod qm;
pub mod servo_hydraulic;
pub mod structure;
