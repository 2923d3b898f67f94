//! The NN feedforward compensators (`dss_nn::nn`): laws (18) and (32) against hand
//! computations and closed forms, closed-loop learning under the matching assumption (15),
//! never-panic properties under proptest, and the composite filtered-regressor law (its
//! regressor, velocity channels and Newton step against independent simulations of `G_yu`,
//! and its learned weights against the model-inverse feedforward in the sampled-data loop).

#[path = "../common/mod.rs"]
mod common;

mod composite_inverse;
mod composite_law;
mod composite_velocity;
mod guard;
mod nn_filters;
mod nn_laws;
mod nn_learning;
mod nn_proptest;
