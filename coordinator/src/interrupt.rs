//! The process-wide "stop requested" flag, set by Ctrl-C / SIGTERM (or by an
//! iceoryx2 wait that reports a termination request) and polled by long
//! operations between units of work.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every long operation to stop at its next safe point.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether a stop has been asked for.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// Installs the Ctrl-C / SIGTERM handler that sets the flag. Idempotent.
pub fn install_handler() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        if let Err(e) = ctrlc::set_handler(request) {
            tracing::warn!("could not install the Ctrl-C handler: {e}");
        }
    });
}
