//! Channel delays of the excitation signals: channel `j` (wheel `j`) is the base signal
//! delayed by `tau_j` (s) and zero before its delay, `d_j(t) = s(t - tau_j)`, `s(t) = 0` for
//! `t < 0`. The delays are given directly or derived as `[0, wheelbase / speed]`.

use crate::config::slot::{Slot, SlotResult, opt_scalar};
use crate::config::{ConfigError, non_negative, positive};

/// Delays of the paper's test: `d2` lags `d1` by 0.85 s (1.7 m wheelbase at 2 m/s).
pub const PAPER_DELAYS: [f64; 2] = [0.0, 0.85];

/// Channel delays: explicit, or `[0, wheelbase / speed]`, or [`PAPER_DELAYS`] when neither is
/// given. Giving both forms is an error.
pub(super) fn resolve_delays(
    delays: &Option<Vec<f64>>,
    wheelbase: Option<f64>,
    speed: Option<f64>,
) -> Result<Vec<f64>, ConfigError> {
    match (delays, wheelbase, speed) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => Err(ConfigError::new(
            "delays",
            "give either `delays` or `wheelbase` and `speed`, not both",
        )),
        (Some(d), None, None) => {
            if d.is_empty() {
                return Err(ConfigError::new("delays", "needs at least one channel"));
            }
            for (j, &v) in d.iter().enumerate() {
                non_negative(&format!("delays[{j}]"), v)?;
            }
            Ok(d.clone())
        }
        (None, Some(w), Some(s)) => {
            positive("wheelbase", w)?;
            positive("speed", s)?;
            Ok(vec![0.0, w / s])
        }
        (None, Some(_), None) => Err(ConfigError::new(
            "speed",
            "is required together with `wheelbase`",
        )),
        (None, None, Some(_)) => Err(ConfigError::new(
            "wheelbase",
            "is required together with `speed`",
        )),
        (None, None, None) => Ok(PAPER_DELAYS.to_vec()),
    }
}

/// Writes `base(t - tau_j)` into `out[j]`, zero where `t < tau_j`.
pub(super) fn eval_delayed(delays: &[f64], t: f64, out: &mut [f64], base: impl Fn(f64) -> f64) {
    assert_eq!(
        out.len(),
        delays.len(),
        "signal eval: out must have {} elements",
        delays.len()
    );
    for (o, &tau) in out.iter_mut().zip(delays) {
        let tl = t - tau;
        *o = if tl < 0.0 { 0.0 } else { base(tl) };
    }
}

/// The key that sets a periodic or step signal's channels: `delays` when given, else
/// `wheelbase`.
pub(super) fn delay_key(delays: &Option<Vec<f64>>) -> &'static str {
    if delays.is_some() {
        "delays"
    } else {
        "wheelbase"
    }
}

/// The paper's delays written out when neither `delays` nor `wheelbase` is given (the
/// resolved scenario).
pub(super) fn default_delays(delays: &mut Option<Vec<f64>>, wheelbase: Option<f64>) {
    if delays.is_none() && wheelbase.is_none() {
        *delays = Some(PAPER_DELAYS.to_vec());
    }
}

/// The sweep slot of the delay keys a periodic or step signal shares (`delays`, `wheelbase`,
/// `speed`); `None` for another field.
pub(super) fn delay_slot<'a>(
    delays: &'a mut Option<Vec<f64>>,
    wheelbase: &'a mut Option<f64>,
    speed: &'a mut Option<f64>,
    field: &str,
    index: Option<usize>,
    path: &str,
) -> Option<SlotResult<'a>> {
    Some(match field {
        "wheelbase" => opt_scalar(wheelbase, index, path),
        "speed" => opt_scalar(speed, index, path),
        "delays" => match delays {
            None => Err(
                "`signal.delays` is not set in the scenario (delays come from \
                 wheelbase/speed or the default): set it, or sample `signal.speed`"
                    .to_string(),
            ),
            Some(d) => match index {
                None => Ok(Slot::Real(d.iter_mut().collect())),
                Some(j) if j < d.len() => Ok(Slot::Real(vec![&mut d[j]])),
                Some(j) => Err(format!(
                    "channel index {j} out of range in `{path}` (channels 0..{})",
                    d.len()
                )),
            },
        },
        _ => return None,
    })
}
