//! A rayon thread pool that survives `fork`.
//!
//! A forked child inherits the pool's memory but none of its worker threads, so work sent to the
//! inherited pool would wait forever (Python's `multiprocessing` with the `fork` start method
//! does exactly this to a `UavBatchEnv` built before the fork). The pool is therefore owned per
//! process: it remembers the pid that built it, and the first call from another pid builds a new
//! pool of the same size there (the inherited one is leaked, not dropped: dropping it would signal
//! threads that do not exist in the child).
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

use rayon::ThreadPool;

use crate::{Error, Result};

/// How often a thread waiting for the pool polls its interrupt hook.
pub const POLL_INTERVAL: Duration = Duration::from_millis(50);

/// Most threads of a batch's pool.
pub const MAX_THREADS: usize = 1024;

pub(crate) struct ProcessPool {
    threads: usize,
    owned: Mutex<(u32, Arc<ThreadPool>)>,
}

fn build(threads: usize) -> Result<ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("uav-batch-{i}"))
        .build()
        .map_err(|e| Error::param("threads", e.to_string()))
}

impl ProcessPool {
    /// A pool of `threads` threads (0: one per core, or `RAYON_NUM_THREADS`; at most
    /// [`MAX_THREADS`]).
    pub fn new(threads: usize) -> Result<Self> {
        if threads > MAX_THREADS {
            return Err(Error::param(
                "threads",
                format!("must be at most {MAX_THREADS}, got {threads}"),
            ));
        }
        Ok(ProcessPool {
            threads,
            owned: Mutex::new((std::process::id(), Arc::new(build(threads)?))),
        })
    }

    /// This process's pool, built anew after a fork.
    fn current(&self) -> Result<Arc<ThreadPool>> {
        let mut owned = self.owned.lock().unwrap_or_else(|e| e.into_inner());
        let pid = std::process::id();
        if owned.0 != pid {
            let fresh = Arc::new(build(self.threads).map_err(|e| {
                Error::InvalidState(format!(
                    "could not start the batch's threads in this forked process: {e}"
                ))
            })?);
            std::mem::forget(std::mem::replace(&mut owned.1, fresh));
            owned.0 = pid;
        }
        Ok(owned.1.clone())
    }

    /// Runs `op` on this process's pool.
    pub fn install<R: Send>(&self, op: impl FnOnce() -> R + Send) -> Result<R> {
        Ok(self.current()?.install(op))
    }

    /// Runs `op` on this process's pool while the calling thread asks `interrupted` every
    /// [`POLL_INTERVAL`] whether to stop; when it says so, `stop` is set (for `op`'s loops to
    /// read) and the call still waits for `op` to return.
    pub fn install_interruptible<R: Send>(
        &self,
        op: impl FnOnce() -> R + Send,
        interrupted: &mut dyn FnMut() -> bool,
        stop: &AtomicBool,
    ) -> Result<R> {
        let pool = self.current()?;
        let (sender, receiver) = mpsc::channel();
        Ok(pool.in_place_scope(|scope| {
            scope.spawn(move |_| {
                // The receiver outlives the scope: the send cannot fail.
                let _ = sender.send(op());
            });
            loop {
                match receiver.recv_timeout(POLL_INTERVAL) {
                    Ok(result) => break Some(result),
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if !stop.load(Ordering::Relaxed) && interrupted() {
                            stop.store(true, Ordering::Relaxed);
                        }
                    }
                    // `op` panicked: the scope re-raises its panic when it ends.
                    Err(mpsc::RecvTimeoutError::Disconnected) => break None,
                }
            }
        }))
        .and_then(|result| {
            result.ok_or_else(|| Error::InvalidState("the batch's worker stopped".into()))
        })
    }

    /// Threads of the pool.
    pub fn current_num_threads(&self) -> usize {
        self.current()
            .map(|pool| pool.current_num_threads())
            .unwrap_or(0)
    }
}
