//! Cooperative interruption of long calls (Ctrl-C from Python). The engine handles no signal
//! itself: a long loop asks a caller-supplied `interrupted` hook every so often whether to stop,
//! and stops with [`Error::Interrupted`] when it says so. The Python bindings' hook runs Python's
//! signal handlers, so a Ctrl-C arrives as the `KeyboardInterrupt` they raise.
use crate::{Error, Result};

/// Units of work (a UAV's physics sub-step, a roadmap milestone connected, a grid cell settled)
/// between two polls of the hook: a few milliseconds of work.
pub const WORK_PER_POLL: usize = 1 << 14;

/// A hook that never interrupts (the plain, non-interruptible calls).
pub fn never() -> bool {
    false
}

/// [`Error::Interrupted`] when `interrupted()` says so.
pub fn check(interrupted: &mut dyn FnMut() -> bool) -> Result<()> {
    if interrupted() {
        return Err(Error::Interrupted);
    }
    Ok(())
}
