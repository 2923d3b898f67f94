//! Adaptive NN feedforward compensators, eqs. (16)-(18) and (24)-(32).
