//! Model blocks: the quasi-motorcycle (QM) substructures and the DSS framework `G0, G1, G2`.

pub mod qm;
