//! A path-traced view in a viewport: each UI frame adds one path per pixel to a band of rows
//! (the frame budget's rows); after each full pass the estimate so far is shown, until the
//! frame has its paths per pixel. Then nothing more is drawn until the view, the tables or
//! the settings change, which starts the estimate again.

use crate::error::RenderError;
use crate::renderer::Renderer;
use crate::renderer::uploaded::Uploaded;
use crate::scene::params::{PathTrace, RenderParams};

/// Where the path-traced view stands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PathProgress {
    /// The frame it estimates.
    key: (RenderParams, Uploaded),
    /// The first row of the next band.
    pub next_row: u32,
    /// Full passes (paths per pixel) shown.
    pub passes: u32,
}

/// What one band did.
pub(super) struct Band {
    /// Rows traced.
    pub rows: u32,
    /// Whether it ended a pass, whose estimate is now in the renderer's frame target.
    pub ended_pass: bool,
}

/// Records the next band of `key`'s frame into `encoder` (at most `rows` rows), starting the
/// estimate afresh when `progress` is for another frame; `None` once it has all its paths.
pub(super) fn next_band(
    progress: &mut Option<PathProgress>,
    renderer: &mut Renderer,
    encoder: &mut wgpu::CommandEncoder,
    key: &(RenderParams, Uploaded),
    trace: &PathTrace,
    rows: u32,
) -> Result<Option<Band>, RenderError> {
    let restart = progress.is_none_or(|p| p.key != *key);
    if restart {
        *progress = Some(PathProgress {
            key: *key,
            next_row: 0,
            passes: 0,
        });
    }
    let Some(p) = progress.as_mut() else {
        return Ok(None);
    };
    // Done once it has its paths, unless bricks are still to arrive: then the pool is
    // polled, and an arrival starts the estimate again.
    if p.passes >= trace.samples {
        if renderer.path_bricks().is_none_or(|b| b.settled()) {
            return Ok(None);
        }
        if !renderer.poll_path_bricks(&key.0)? {
            return Ok(Some(Band {
                rows: 0,
                ended_pass: false,
            }));
        }
        p.passes = 0;
        p.next_row = 0;
    }
    let height = key.0.size[1];
    let first = p.next_row;
    let end = first.saturating_add(rows.max(1)).min(height);
    let finished =
        renderer.encode_path_band(encoder, &key.0, trace, [first, end], restart, false)?;
    // A restart for arrived bricks (at a pass's start) dropped the passes before.
    p.passes = renderer.path_passes();
    p.next_row = if finished.is_some() { 0 } else { end };
    Ok(Some(Band {
        rows: end - first,
        ended_pass: finished.is_some(),
    }))
}
