//! The channels' pre-integrated tables, computed on a thread of their own as the scalar table
//! is on the table engine: requested when what they show changes, picked up by polling, never
//! waited for. A newer request cancels the one it replaces.

use std::sync::mpsc::{Receiver, TryRecvError};

use voltf_core::Progress;
use voltf_core::preint::PreintTable;

use crate::scene::channel_recipe::preintegrate_channels;
use crate::scene::recipe::TableSpec;

/// One request: its tables' sources, computed off the caller's thread.
pub struct ChannelTableJob {
    receive: Receiver<Result<Vec<PreintTable>, String>>,
    progress: Progress,
}

impl ChannelTableJob {
    /// Starts computing the tables of `specs` (channel, source) in order.
    pub fn start(specs: Vec<(usize, TableSpec)>) -> Result<Self, String> {
        let (send, receive) = std::sync::mpsc::channel();
        let progress = Progress::new();
        let worker = progress.clone();
        std::thread::Builder::new()
            .name("voltf-channel-tables".to_owned())
            .spawn(move || {
                // The scene may have moved on: nothing to tell then.
                send.send(preintegrate_channels(&specs, &worker)).ok();
            })
            .map_err(|e| format!("cannot start a thread for the channels' tables: {e}"))?;
        Ok(Self { receive, progress })
    }

    /// The tables once computed (or why not); `None` while they are being computed.
    pub fn poll(&self) -> Option<Result<Vec<PreintTable>, String>> {
        match self.receive.try_recv() {
            Ok(result) => Some(result),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                Some(Err("the channels' table worker stopped".to_owned()))
            }
        }
    }
}

impl Drop for ChannelTableJob {
    /// A replaced or dropped request stops at its next check.
    fn drop(&mut self) {
        self.progress.cancel();
    }
}
