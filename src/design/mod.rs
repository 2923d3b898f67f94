//! Controller design: augmented DSS system (36), LQR/Kalman 2-DOF controller (37)-(39),
//! closed loop (12).
