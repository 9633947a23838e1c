//! The 2D editor's histograms for one channel of a multi-channel image: its value × |∇|, its
//! value × f″ along ∇, or its value × another channel's value (the joint histogram a TF over
//! two channels is drawn on). Each is computed on a background thread the first time the
//! editor shows that plane, then kept for the image; nothing runs while no new plane is asked.

use std::collections::HashMap;
use std::sync::Arc;

use anyhow::Context as _;
use voltf_core::histogram::Histogram2d;
use voltf_core::tf::two_d::Axis;

use crate::gui::job::{Job, JobState};
use crate::gui::loaded::ImageChannels;
use crate::gui::workbench::loader::{GRADIENT_BINS, SECOND_HISTOGRAM_VOXELS, VALUE_BINS};

/// A plane: the channel whose values run along it and the vertical axis.
type PlaneKey = (usize, Axis);

/// The planes computed so far for one image, and the one being computed.
#[derive(Default)]
pub struct ChannelPlanes {
    /// The image the planes are of (its channel 0, compared by identity).
    image: Option<Arc<voltf_core::Volume>>,
    ready: HashMap<PlaneKey, Histogram2d>,
    job: Option<(PlaneKey, Job<Histogram2d>)>,
    /// The last plane that could not be computed, and why.
    failed: Option<(PlaneKey, String)>,
}

impl ChannelPlanes {
    /// Asks for channel `channel`'s plane over `axis` on `channels` (starting its job unless it
    /// is ready, failed or already running); takes in a finished job first. A new image drops
    /// the planes of the old one.
    pub fn request(
        &mut self,
        ctx: &egui::Context,
        channels: &ImageChannels,
        second_derivative: &[[f64; 2]],
        channel: usize,
        axis: Axis,
    ) {
        let image = channels.volumes.first();
        if self.image.as_ref().map(Arc::as_ptr) != image.map(Arc::as_ptr) {
            *self = Self {
                image: image.cloned(),
                ..Self::default()
            };
        }
        self.poll();
        let key = (channel, axis);
        let busy = self.job.is_some();
        if busy || self.ready.contains_key(&key) || self.failed.as_ref().is_some_and(|f| f.0 == key)
        {
            return;
        }
        let Some(volume) = channels.volumes.get(channel).cloned() else {
            return;
        };
        let other = match axis {
            Axis::Channel(b) => match channels.volumes.get(b) {
                Some(v) => Some(Arc::clone(v)),
                None => return,
            },
            _ => None,
        };
        let f_range = second_derivative
            .get(channel)
            .copied()
            .unwrap_or([-1.0, 1.0]);
        let spawned = Job::spawn("channel plane", ctx, move |job| {
            job.set_stage("channel histogram");
            let plane = match (axis, other) {
                (Axis::Channel(_), Some(other)) => voltf_core::histogram::histogram_2d_channels(
                    &volume,
                    &other,
                    VALUE_BINS,
                    GRADIENT_BINS,
                    &job.progress,
                ),
                (Axis::SecondDerivative, _) => {
                    let stride = volume.voxel_count().div_ceil(SECOND_HISTOGRAM_VOXELS);
                    voltf_core::histogram::histogram_2d_second_derivative(
                        &volume,
                        f_range,
                        VALUE_BINS,
                        GRADIENT_BINS,
                        stride,
                        &job.progress,
                    )
                }
                _ => voltf_core::histogram::histogram_2d(
                    &volume,
                    VALUE_BINS,
                    GRADIENT_BINS,
                    &job.progress,
                ),
            };
            plane.context("cancelled")
        });
        match spawned {
            Ok(job) => self.job = Some((key, job)),
            Err(e) => self.failed = Some((key, format!("{e:#}"))),
        }
    }

    /// Takes in the running job's plane once it is done.
    fn poll(&mut self) {
        let Some((key, job)) = &self.job else {
            return;
        };
        match job.poll() {
            JobState::Running => {}
            JobState::Done(Ok(plane)) => {
                self.ready.insert(*key, plane);
                self.job = None;
            }
            JobState::Done(Err(e)) => {
                self.failed = Some((*key, format!("{e:#}")));
                self.job = None;
            }
        }
    }

    /// Channel `channel`'s plane over `axis`, once computed.
    pub fn plane(&self, channel: usize, axis: Axis) -> Option<&Histogram2d> {
        self.ready.get(&(channel, axis))
    }

    /// What the editor says of a plane that is not ready: its progress, or why it failed.
    pub fn status(&self, channel: usize, axis: Axis) -> Option<String> {
        if let Some((key, job)) = &self.job
            && *key == (channel, axis)
        {
            return Some(format!(
                "computing the histogram… {:.0} %",
                100.0 * job.fraction()
            ));
        }
        self.failed
            .as_ref()
            .filter(|f| f.0 == (channel, axis))
            .map(|f| format!("no histogram: {}", f.1))
    }
}
