//! Why the renderer could not do what it was asked.

/// A renderer failure; the message names the problem and the numbers involved.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter or device could be had.
    #[error("no usable GPU adapter: {0}")]
    NoAdapter(String),
    /// The volume has a zero dimension or cannot be made to fit any texture.
    #[error("volume {dims:?} cannot be uploaded: {why}")]
    Volume {
        /// The volume's dimensions.
        dims: [usize; 3],
        /// What is wrong.
        why: String,
    },
    /// A table is empty or larger than the device allows.
    #[error("{what} of {len} entries cannot be uploaded: {why}")]
    Table {
        /// Which table.
        what: &'static str,
        /// Its entries along one side.
        len: usize,
        /// What is wrong.
        why: String,
    },
    /// The technique needs a table that has not been given.
    #[error("{0}: no table has been set")]
    MissingTable(&'static str),
    /// The pre-integrated table was computed for another step.
    #[error(
        "the pre-integrated table was computed for a step of {table} world units, the frame \
         steps {frame}; recompute it for this step"
    )]
    StepMismatch {
        /// The table's segment length, world units.
        table: f64,
        /// The frame's step, world units.
        frame: f64,
    },
    /// A parameter of the frame is out of range.
    #[error("{0}")]
    Params(String),
    /// The device was lost (a driver reset, or destroyed); a fresh device is needed.
    #[error("the GPU device was lost ({0})")]
    DeviceLost(String),
    /// The device reported an error outside any error scope.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Reading the image back failed.
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}

/// Runs `f` inside out-of-memory and validation error scopes, so a failed allocation or an
/// invalid call comes back as an error instead of reaching wgpu's default handler (which
/// panics).
pub(crate) fn captured<T>(device: &wgpu::Device, f: impl FnOnce() -> T) -> Result<T, wgpu::Error> {
    let out_of_memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    // Scopes pop in reverse order of their creation.
    let invalid = pollster::block_on(validation.pop());
    let oom = pollster::block_on(out_of_memory.pop());
    match invalid.or(oom) {
        Some(e) => Err(e),
        None => Ok(value),
    }
}

/// `text` on one line: wgpu's messages span several ("Caused by: …").
pub(crate) fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}
