//! The rigid-body truth as a registered model ([`TruthSpec`]): its plant, summary, work
//! estimate, sweep key paths and slots, resolved form, actuator limits and constructor.

use super::{RigidBodyConfig, RigidBodyTruth};
use crate::config::ConfigError;
use crate::config::human::{pair4 as pair, rounded, sig4 as sig};
use crate::config::slot::{Slot, SlotResult, channels, integer, scalar};
use crate::model::PlantKind;
use crate::model::QmParams;
use crate::truth::{PhysicalSubstructure, SensorConfig, TruthError, TruthPlant, TruthSpec};

/// One RK4 substep of the rigid-body truth (4 derivative evaluations with 4 `tanh` each),
/// flop, for the resource estimate.
const RIGID_SUBSTEP_FLOP: f64 = 600.0;

impl TruthSpec for RigidBodyConfig {
    fn model(&self) -> &'static str {
        "rigid-body"
    }
    fn plant(&self) -> PlantKind {
        PlantKind::Qm
    }
    fn validate(&self) -> Result<(), ConfigError> {
        RigidBodyConfig::validate(self)
    }
    fn summary(&self) -> String {
        let mut parts = Vec::new();
        if self.body.mass_scale != 1.0 || self.body.inertia_scale != 1.0 {
            parts.push(format!(
                "body mass x{}, inertia x{}",
                sig(self.body.mass_scale),
                sig(self.body.inertia_scale)
            ));
        }
        let s = &self.strut;
        if s.coulomb_friction != [0.0; 2] {
            parts.push(format!(
                "strut friction {} N",
                pair(s.coulomb_friction, 1.0)
            ));
        }
        if s.cubic_stiffness != [0.0; 2] || s.rebound_ratio != [1.0; 2] {
            parts.push("nonlinear struts".into());
        }
        let a = &self.actuator;
        if let Some(g) = a.gain {
            parts.push(format!("actuator gain {}", pair(g, 1.0)));
        }
        if let Some(p) = a.pole {
            parts.push(format!("pole {} rad/s", pair(p, 1.0)));
        }
        if a.lag != [0.0; 2] {
            parts.push(format!("lag {} ms", pair(a.lag, 1e3)));
        }
        if a.delay_samples > 0 {
            parts.push(format!(
                "delay {} sample{}",
                a.delay_samples,
                if a.delay_samples == 1 { "" } else { "s" }
            ));
        }
        parts.push(format!("{} RK4 substeps", self.substeps));
        format!("rigid-body truth: {}", parts.join(", "))
    }
    fn work(&self, runs: f64, n: f64, _nu: f64) -> Vec<(&'static str, String, f64, f64)> {
        vec![
            (
                "truth.substeps",
                format!(
                    "truth: {} runs x {} samples x {} RK4 substeps",
                    rounded(runs),
                    rounded(n),
                    self.substeps
                ),
                0.0,
                runs * n * self.substeps as f64 * RIGID_SUBSTEP_FLOP,
            ),
            (
                "truth.actuator.delay_samples",
                format!(
                    "truth: actuator delay line of {} samples x {} runs",
                    self.actuator.delay_samples,
                    rounded(runs)
                ),
                runs * 16.0 * self.actuator.delay_samples as f64,
                0.0,
            ),
        ]
    }
    fn sweep_paths(&self) -> &'static [&'static str] {
        &[
            "truth.body.mass_scale",
            "truth.body.inertia_scale",
            "truth.strut.stiffness_scale",
            "truth.strut.damping_scale",
            "truth.strut.cubic_stiffness",
            "truth.strut.rebound_ratio",
            "truth.strut.coulomb_friction",
            "truth.strut.damping_switch_velocity",
            "truth.strut.friction_velocity",
            "truth.actuator.gain",
            "truth.actuator.pole",
            "truth.actuator.lag",
            "truth.actuator.velocity_limit",
            "truth.actuator.stroke_limit",
            "truth.actuator.delay_samples",
        ]
    }
    fn slot(
        &mut self,
        field: &str,
        idx: Option<usize>,
        p: &str,
        rig: &QmParams,
    ) -> Option<SlotResult<'_>> {
        let (b, s, a) = (&mut self.body, &mut self.strut, &mut self.actuator);
        Some(match field {
            "body.mass_scale" => scalar(&mut b.mass_scale, idx, p),
            "body.inertia_scale" => scalar(&mut b.inertia_scale, idx, p),
            "strut.stiffness_scale" => channels(&mut s.stiffness_scale, idx, p),
            "strut.damping_scale" => channels(&mut s.damping_scale, idx, p),
            "strut.cubic_stiffness" => channels(&mut s.cubic_stiffness, idx, p),
            "strut.rebound_ratio" => channels(&mut s.rebound_ratio, idx, p),
            "strut.coulomb_friction" => channels(&mut s.coulomb_friction, idx, p),
            "strut.damping_switch_velocity" => scalar(&mut s.damping_switch_velocity, idx, p),
            "strut.friction_velocity" => scalar(&mut s.friction_velocity, idx, p),
            "actuator.gain" => channels(a.gain.get_or_insert(rig.actuator_gain), idx, p),
            "actuator.pole" => channels(a.pole.get_or_insert(rig.actuator_pole), idx, p),
            "actuator.lag" => channels(&mut a.lag, idx, p),
            "actuator.velocity_limit" | "actuator.stroke_limit" => {
                let v = if field == "actuator.velocity_limit" {
                    &mut a.velocity_limit
                } else {
                    &mut a.stroke_limit
                };
                match v {
                    Some(v) => channels(v, idx, p),
                    None => Err(format!(
                        "`truth.{field}` is not set in the scenario (no limit): set it to sample it"
                    )),
                }
            }
            "actuator.delay_samples" => integer(Slot::Usize(&mut a.delay_samples), idx, p),
            _ => return None,
        })
    }
    fn resolve(&mut self, rig: &QmParams) {
        self.actuator.gain.get_or_insert(rig.actuator_gain);
        self.actuator.pole.get_or_insert(rig.actuator_pole);
    }
    fn delay_samples(&self) -> usize {
        self.actuator.delay_samples
    }
    fn actuator_limits(&self, j: usize) -> (Option<f64>, Option<f64>) {
        let a = &self.actuator;
        (
            a.stroke_limit.and_then(|s| s.get(j).copied()),
            a.velocity_limit.and_then(|v| v.get(j).copied()),
        )
    }
    fn build(
        &self,
        sensors: &SensorConfig,
        plant: TruthPlant<'_>,
        ts: f64,
    ) -> Result<Box<dyn PhysicalSubstructure>, TruthError> {
        let params = crate::truth::qm_plant(plant, sensors, "rigid-body")?;
        RigidBodyConfig::validate(self).map_err(|e| e.within("truth"))?;
        Ok(Box::new(RigidBodyTruth::new(self, sensors, params, ts)?))
    }
}
