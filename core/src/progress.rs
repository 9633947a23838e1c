//! A progress and cancellation handle shared between a worker and the thread that watches it.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Returned by long computations when their [`Progress`] was cancelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

#[derive(Debug, Default)]
struct Inner {
    done: AtomicU64,
    total: AtomicU64,
    cancelled: AtomicBool,
}

/// Progress of one long computation, cheap to clone and to update from many threads.
///
/// The worker calls [`Progress::set_total`] once and [`Progress::advance`] as it goes, and
/// checks [`Progress::check`] between chunks; a watcher reads [`Progress::fraction`] and may call
/// [`Progress::cancel`].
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

    /// Asks the worker to stop at its next check.
    pub fn cancel(&self) {
        self.inner.cancelled.store(true, Ordering::Relaxed);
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
}
