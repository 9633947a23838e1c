//! A progress and cancellation handle shared between a worker and the thread that watches it.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};

/// Returned by long computations when their [`Progress`] was cancelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

#[derive(Debug, Default)]
struct Inner {
    done: AtomicU64,
    total: AtomicU64,
    cancelled: AtomicBool,
    /// Whether the worker may pause on a failure a retry may heal.
    pausable: AtomicBool,
    /// Why the worker is paused, while it is.
    paused: Mutex<Option<String>>,
    /// Wakes a paused worker (resume or cancel).
    wake: Condvar,
}

/// Progress of one long computation, cheap to clone and to update from many threads.
///
/// The worker calls [`Progress::set_total`] once and [`Progress::advance`] as it goes, and
/// checks [`Progress::check`] between chunks; a watcher reads [`Progress::fraction`] and may call
/// [`Progress::cancel`]. A worker that was allowed to ([`Progress::allow_pause`]) may pause on a
/// failure a retry may heal (a network read): it waits in [`Progress::pause`] until the watcher
/// calls [`Progress::resume`] (it tries again) or [`Progress::cancel`].
#[derive(Clone, Debug, Default)]
pub struct Progress {
    inner: Arc<Inner>,
}

impl Progress {
    /// A fresh handle: nothing done, not cancelled.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the amount of work (in any unit the worker chooses) and resets what is done.
    pub fn set_total(&self, total: u64) {
        self.inner.done.store(0, Ordering::Relaxed);
        self.inner.total.store(total, Ordering::Relaxed);
    }

    /// Records `amount` more units done.
    pub fn advance(&self, amount: u64) {
        self.inner.done.fetch_add(amount, Ordering::Relaxed);
    }

    /// Fraction done in `[0, 1]`; 0 before the total is known.
    pub fn fraction(&self) -> f32 {
        let total = self.inner.total.load(Ordering::Relaxed);
        if total == 0 {
            return 0.0;
        }
        let done = self.inner.done.load(Ordering::Relaxed).min(total);
        (done as f64 / total as f64) as f32
    }

    /// Asks the worker to stop at its next check (or at once, when paused).
    pub fn cancel(&self) {
        self.inner.cancelled.store(true, Ordering::Relaxed);
        let _paused = self.lock_paused();
        self.inner.wake.notify_all();
    }

    /// Lets the worker pause on a failure a retry may heal rather than fail; for a watcher
    /// that can resume it (a window, not a command line).
    pub fn allow_pause(&self) {
        self.inner.pausable.store(true, Ordering::Relaxed);
    }

    /// Whether [`Progress::allow_pause`] was called.
    pub fn can_pause(&self) -> bool {
        self.inner.pausable.load(Ordering::Relaxed)
    }

    /// Pauses the worker because of `why` until [`Progress::resume`] (`Ok`: try again) or
    /// [`Progress::cancel`] (`Err`).
    pub fn pause(&self, why: &str) -> Result<(), Cancelled> {
        let mut paused = self.lock_paused();
        *paused = Some(why.to_owned());
        while paused.is_some() && !self.is_cancelled() {
            paused = self
                .inner
                .wake
                .wait(paused)
                .unwrap_or_else(PoisonError::into_inner);
        }
        *paused = None;
        self.check()
    }

    /// Why the worker is paused, while it is.
    pub fn paused(&self) -> Option<String> {
        self.lock_paused().clone()
    }

    /// Lets a paused worker try again.
    pub fn resume(&self) {
        *self.lock_paused() = None;
        self.inner.wake.notify_all();
    }

    fn lock_paused(&self) -> std::sync::MutexGuard<'_, Option<String>> {
        self.inner
            .paused
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    /// Whether [`Progress::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.inner.cancelled.load(Ordering::Relaxed)
    }

    /// `Err(Cancelled)` once cancelled: call between chunks of work and propagate with `?`.
    pub fn check(&self) -> Result<(), Cancelled> {
        if self.is_cancelled() {
            Err(Cancelled)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fraction_and_cancel() {
        let p = Progress::new();
        assert!((p.fraction() - 0.0).abs() < f32::EPSILON);
        p.set_total(4);
        p.clone().advance(1);
        assert!((p.fraction() - 0.25).abs() < 1e-6);
        p.advance(10);
        assert!((p.fraction() - 1.0).abs() < 1e-6);
        assert!(p.check().is_ok());
        p.clone().cancel();
        assert_eq!(p.check(), Err(Cancelled));
    }

    #[test]
    fn a_paused_worker_waits_for_resume_or_cancel() {
        for cancel in [false, true] {
            let p = Progress::new();
            p.allow_pause();
            let worker = {
                let p = p.clone();
                std::thread::Builder::new()
                    .name("paused-worker".into())
                    .spawn(move || p.pause("the server went away"))
                    .unwrap()
            };
            while p.paused().is_none() {
                std::thread::yield_now();
            }
            assert_eq!(p.paused().as_deref(), Some("the server went away"));
            if cancel {
                p.cancel();
            } else {
                p.resume();
            }
            let outcome = worker.join().unwrap();
            assert_eq!(outcome, if cancel { Err(Cancelled) } else { Ok(()) });
            assert_eq!(p.paused(), None);
        }
    }
}
