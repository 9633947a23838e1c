//! A device's health: whether it was lost, and the errors no error scope caught.
//!
//! wgpu's default handler for an uncaught error panics, and every call on a lost device is
//! such an error; a driver reset (a GPU timeout on a long frame, say) would take the whole
//! program down with the user's unsaved edits. [`DeviceHealth::watch`] replaces the handler
//! with one that records the error and registers a device-lost callback, so the host can report
//! the loss and rebuild its renderer on a fresh device instead.

use std::sync::{Arc, Mutex, PoisonError};

use crate::error::RenderError;

/// What has gone wrong with one device so far.
#[derive(Debug, Default)]
struct Health {
    lost: Option<String>,
    error: Option<String>,
}

/// A shared record of a device's loss and uncaught errors (cheap to clone).
#[derive(Clone, Debug, Default)]
pub struct DeviceHealth {
    health: Arc<Mutex<Health>>,
}

impl DeviceHealth {
    /// Watches `device`: installs the device-lost callback and the uncaught-error handler.
    /// Replaces any earlier ones; call once per device.
    pub fn watch(device: &wgpu::Device) -> Self {
        let this = Self::default();
        let lost = this.clone();
        device.set_device_lost_callback(move |reason, message| {
            let why = match reason {
                wgpu::DeviceLostReason::Destroyed => "the device was destroyed",
                wgpu::DeviceLostReason::Unknown => "the driver reset or removed it",
            };
            let message = message.trim();
            lost.with(|h| {
                h.lost = Some(if message.is_empty() {
                    why.to_owned()
                } else {
                    format!("{why}: {message}")
                });
            });
        });
        let errors = this.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            let line = crate::error::one_line(&error.to_string());
            errors.with(|h| h.error = Some(line));
        }));
        this
    }

    fn with<T>(&self, f: impl FnOnce(&mut Health) -> T) -> T {
        f(&mut self.health.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// Why the device was lost, once it has been.
    pub fn lost(&self) -> Option<String> {
        self.with(|h| h.lost.clone())
    }

    /// `Err(DeviceLost)` once the device is lost: check before using it.
    pub fn check(&self) -> Result<(), RenderError> {
        match self.lost() {
            Some(why) => Err(RenderError::DeviceLost(why)),
            None => Ok(()),
        }
    }

    /// The latest uncaught error since the last call (the device's loss first, if lost), as
    /// an error for the work that just ran.
    pub fn take_error(&self) -> Result<(), RenderError> {
        self.check()?;
        match self.with(|h| h.error.take()) {
            Some(error) => Err(RenderError::Gpu(error)),
            None => Ok(()),
        }
    }
}
