//! Ctrl-C inside long engine calls: the hook the engine polls (`rust_core::interrupt`) runs
//! Python's signal handlers, and the exception a handler raises (`KeyboardInterrupt` for Ctrl-C)
//! is the call's result, raised once the engine has returned.
use pyo3::prelude::*;

use crate::errors::IntoPyResult;

/// The signal check of one call (see the module doc).
#[derive(Default)]
pub struct Signals {
    raised: Option<PyErr>,
}

impl Signals {
    /// The engine's hook: runs Python's pending signal handlers (only the main thread has any)
    /// and says whether one raised.
    pub fn interrupted(&mut self) -> bool {
        if self.raised.is_none() {
            self.raised = Python::attach(|py| py.check_signals()).err();
        }
        self.raised.is_some()
    }

    /// The handler's exception if one was raised, else the engine's `result`.
    pub fn result<T>(self, result: rust_core::Result<T>) -> PyResult<T> {
        match self.raised {
            Some(err) => Err(err),
            None => result.py_err(),
        }
    }
}
