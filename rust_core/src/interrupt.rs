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

/// Counts the units of work a long call has done and asks its hook once every
/// [`WORK_PER_POLL`] of them: what a call hands down to the loops it runs.
pub struct Poll<'a> {
    hook: Option<&'a mut dyn FnMut() -> bool>,
    work: usize,
}

impl<'a> Poll<'a> {
    /// A counter that asks `hook`.
    pub fn new(hook: &'a mut dyn FnMut() -> bool) -> Self {
        Poll {
            hook: Some(hook),
            work: 0,
        }
    }

    /// A counter that never interrupts (the plain, non-interruptible calls).
    pub fn never() -> Poll<'static> {
        Poll {
            hook: None,
            work: 0,
        }
    }

    /// `units` more units of work done: [`Error::Interrupted`] when they complete a
    /// [`WORK_PER_POLL`] and the hook, asked then, says so.
    pub fn work(&mut self, units: usize) -> Result<()> {
        self.work = self.work.saturating_add(units);
        if self.work < WORK_PER_POLL {
            return Ok(());
        }
        self.work = 0;
        match self.hook.as_mut() {
            Some(hook) => check(*hook),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hook_is_asked_once_per_work_per_poll_units() {
        let mut asked = 0;
        let mut hook = || {
            asked += 1;
            asked == 3
        };
        {
            let mut poll = Poll::new(&mut hook);
            for _ in 0..2 * WORK_PER_POLL - 1 {
                poll.work(1).expect("the hook said go on");
            }
            poll.work(1).expect("asked the second time: go on");
            poll.work(WORK_PER_POLL - 1).expect("not asked");
            assert!(matches!(poll.work(1), Err(Error::Interrupted)));
        }
        assert_eq!(asked, 3);
    }
}
