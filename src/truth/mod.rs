//! Truth models of the physical substructure (the simulated rig).
