//! The value a sweep key path addresses inside a configuration (`[sweep]` samples it):
//! one or more real numbers, or an integer count. Each section resolves its own keys
//! (the signal kinds in `signal/`, the truth models in `truth/`, the scenario's other
//! sections in `scenario/key_path.rs`) with the helpers here, so the messages agree.

/// What a key path resolves to.
pub enum Slot<'a> {
    /// Real values (one, or every channel of a per-channel value).
    Real(Vec<&'a mut f64>),
    /// An integer count.
    Usize(&'a mut usize),
    /// A 64-bit integer (seed).
    U64(&'a mut u64),
}

/// A slot, or why the path addresses none (the message names the path).
pub type SlotResult<'a> = Result<Slot<'a>, String>;

/// A real scalar: `path` takes no index.
///
/// # Errors
/// An index was given.
pub fn scalar<'a>(x: &'a mut f64, index: Option<usize>, path: &str) -> SlotResult<'a> {
    match index {
        None => Ok(Slot::Real(vec![x])),
        Some(_) => Err(format!("`{path}` is a scalar and takes no index")),
    }
}

/// An optional real scalar, which must be set to be sampled.
///
/// # Errors
/// The value is not set, or an index was given.
pub fn opt_scalar<'a>(x: &'a mut Option<f64>, index: Option<usize>, path: &str) -> SlotResult<'a> {
    match x {
        Some(v) => scalar(v, index, path),
        None => Err(format!(
            "`{path}` is not set in the scenario: set it to sample it"
        )),
    }
}

/// A per-channel value: every channel (no index) or channel `j`.
///
/// # Errors
/// `j` out of range.
pub fn channels<'a>(arr: &'a mut [f64], index: Option<usize>, path: &str) -> SlotResult<'a> {
    let n = arr.len();
    match index {
        None => Ok(Slot::Real(arr.iter_mut().collect())),
        Some(j) if j < n => Ok(Slot::Real(vec![&mut arr[j]])),
        Some(j) => Err(format!(
            "channel index {j} out of range in `{path}` (channels 0..{n})"
        )),
    }
}

/// An integer count or seed: `path` takes no index.
///
/// # Errors
/// An index was given.
pub fn integer<'a>(slot: Slot<'a>, index: Option<usize>, path: &str) -> SlotResult<'a> {
    match index {
        None => Ok(slot),
        Some(_) => Err(format!("`{path}` is a scalar and takes no index")),
    }
}
