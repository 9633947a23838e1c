//! Work on a named background thread with progress, cancellation and a result the UI polls.

use std::sync::mpsc;
use std::sync::{Arc, Mutex};

use voltf_core::Progress;

/// A running (or finished) background computation producing a `T`.
pub struct Job<T> {
    progress: Progress,
    stage: Arc<Mutex<String>>,
    receiver: mpsc::Receiver<anyhow::Result<T>>,
}

/// What [`Job::poll`] found.
pub enum JobState<T> {
    /// Still working.
    Running,
    /// Finished with this result.
    Done(anyhow::Result<T>),
}

/// What a job's closure gets: the progress handle and a way to name the current stage.
pub struct JobContext {
    /// Progress and cancellation.
    pub progress: Progress,
    stage: Arc<Mutex<String>>,
}

impl JobContext {
    /// Names what the job does now ("loading", "2D histogram"); shown beside the progress bar.
    pub fn set_stage(&self, stage: &str) {
        if let Ok(mut s) = self.stage.lock() {
            stage.clone_into(&mut s);
        }
    }
}

impl<T: Send + 'static> Job<T> {
    /// Starts `work` on a thread named `name`; `ctx` is repainted when it finishes.
    pub fn spawn(
        name: &str,
        ctx: &egui::Context,
        work: impl FnOnce(&JobContext) -> anyhow::Result<T> + Send + 'static,
    ) -> anyhow::Result<Self> {
        let progress = Progress::new();
        let stage = Arc::new(Mutex::new(String::from("starting")));
        let (sender, receiver) = mpsc::channel();
        let job_ctx = JobContext {
            progress: progress.clone(),
            stage: stage.clone(),
        };
        let repaint = ctx.clone();
        std::thread::Builder::new()
            .name(name.to_owned())
            .spawn(move || {
                let result = work(&job_ctx);
                // The receiver may be gone (the job was replaced): nothing to report then.
                let _ = sender.send(result);
                repaint.request_repaint();
            })?;
        Ok(Self {
            progress,
            stage,
            receiver,
        })
    }

    /// Checks for the result without blocking.
    pub fn poll(&self) -> JobState<T> {
        match self.receiver.try_recv() {
            Ok(result) => JobState::Done(result),
            Err(mpsc::TryRecvError::Empty) => JobState::Running,
            Err(mpsc::TryRecvError::Disconnected) => JobState::Done(Err(anyhow::anyhow!(
                "the background job stopped unexpectedly"
            ))),
        }
    }

    /// Fraction of the current stage done.
    pub fn fraction(&self) -> f32 {
        self.progress.fraction()
    }

    /// The current stage's name.
    pub fn stage(&self) -> String {
        self.stage.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Asks the job to stop; its result will be an error.
    pub fn cancel(&self) {
        self.progress.cancel();
    }

    /// Why the job is paused (it waits for [`Job::resume`] or [`Job::cancel`]), while it is.
    pub fn paused(&self) -> Option<String> {
        self.progress.paused()
    }

    /// Lets a paused job try again.
    pub fn resume(&self) {
        self.progress.resume();
    }
}
