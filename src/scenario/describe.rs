//! One-line descriptions of a scenario's test for report headings and `run.json`, made from
//! its values (the actual signal, rig and truth), not from the paper's text.

use super::Scenario;
use super::components::NumericalConfig;
use crate::model::PlantKind;

/// A number with at most 4 significant digits, without trailing zeros.
use crate::config::human::{pair4 as pair, sig4 as sig};

/// The plant the controller is designed for, e.g. `QM rig (m3 = 229 kg, J = 62.7 kg m², L =
/// 1.6 m)` or `general DSS from transfer functions (1 output, 1 input, 1 excitation)`.
pub fn plant_summary(sc: &Scenario) -> String {
    if let (PlantKind::Components, Some(c)) = (sc.plant, &sc.components) {
        let numerical = match &c.numerical {
            NumericalConfig::Structure(s) => format!(
                "a structure of {} DOFs with {} interface DOF(s)",
                s.n_dofs(),
                s.interface_dofs.len()
            ),
            NumericalConfig::StateSpace(s) => {
                format!("a state space of {} states", s.a.len())
            }
        };
        return format!(
            "component DSS: numerical substructure {numerical}, a servo-hydraulic transfer \
             system on a specimen (m_e = {} kg, k_e = {} N/m)",
            sig(c.specimen.m_e),
            sig(c.specimen.k_e)
        );
    }
    match (sc.plant, &sc.tf) {
        (PlantKind::Tf, Some(tf)) => format!(
            "general DSS from transfer functions ({} output(s), {} input(s), {} excitation(s))",
            tf.g1.len(),
            tf.g0.first().map_or(0, Vec::len),
            tf.g1.first().map_or(0, Vec::len)
        ),
        _ => {
            let r = &sc.rig;
            format!(
                "QM rig (m3 = {} kg, J = {} kg m², L = {} m, k3 = {} N/m, actuator {} / (s + {}))",
                sig(r.m3),
                sig(r.j),
                sig(r.l),
                pair(r.k3, 1.0),
                pair(r.actuator_gain, 1.0),
                pair(r.actuator_pole, 1.0)
            )
        }
    }
}

/// The simulated physical substructure, e.g. `rigid-body truth: body mass x1.1, inertia x1.1,
/// strut friction 15 N, actuator gain 40, pole 34 rad/s, lag 2 ms, delay 1 sample, 8 RK4
/// substeps`.
pub fn truth_summary(sc: &Scenario) -> String {
    sc.truth.spec().summary()
}

/// The lines of a report's "Test" section: the excitation (the section heading), plant,
/// truth, sample time and controllers.
pub fn test_lines(sc: &Scenario, duration: f64) -> Vec<String> {
    vec![
        sc.signal.summary(),
        format!("plant (design): {}", plant_summary(sc)),
        format!("rig (simulated): {}", truth_summary(sc)),
        format!(
            "sample time {} ms, {} samples ({} s)",
            sig(sc.sample_time * 1e3),
            (duration / sc.sample_time).round() as u64 + 1,
            sig(duration)
        ),
        format!(
            "controllers: {}",
            sc.controllers
                .iter()
                .map(|c| c.id())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ]
}
