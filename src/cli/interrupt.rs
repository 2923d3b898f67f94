//! Ctrl-C / SIGTERM handling: the first signal sets a flag that long loops poll (the
//! simulation through `RunObserver::should_stop`, file writing between files), so an
//! interrupted command stops cleanly and leaves only complete files behind; every file is
//! written to a temporary name and renamed, so no half-written file carries a final name.

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once; later calls are no-ops).
pub fn install() {
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
}

/// True once Ctrl-C (SIGINT) or SIGTERM was received.
pub fn requested() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Exit code of an interrupted command (128 + SIGINT, as shells report it).
pub const EXIT_CODE: u8 = 130;
