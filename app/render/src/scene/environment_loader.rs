//! The live scene's environment: read and pre-filtered on a thread of its own (a file read and
//! a pre-filter take a few hundred milliseconds), picked up by polling, never waited for; the
//! last few are kept so that switching back is immediate.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError};

use voltf_core::environment::{EnvironmentSource, Prefiltered};

/// How many pre-filtered environments are kept.
const KEPT: usize = 4;

/// Where the environment a scene wants stands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EnvironmentState {
    /// The scene is not lit by an environment.
    NotNeeded,
    /// Being read and pre-filtered.
    Pending,
    /// Ready.
    Ready,
    /// It could not be read (one line naming the file).
    Failed(String),
}

/// Reads and pre-filters environments off the caller's thread.
#[derive(Default)]
pub struct EnvironmentLoader {
    wanted: Option<EnvironmentSource>,
    pending: Option<(EnvironmentSource, Receiver<Result<Prefiltered, String>>)>,
    /// Most recently used last.
    kept: Vec<(EnvironmentSource, u64, Arc<Prefiltered>)>,
    failed: Option<(EnvironmentSource, String)>,
}

impl EnvironmentLoader {
    /// Asks for `source` (`None`: none); starts reading it unless it is kept or being read.
    pub fn want(&mut self, source: Option<&EnvironmentSource>) {
        self.wanted = source.cloned();
        let Some(source) = source else {
            return;
        };
        let known = self.kept.iter().any(|(s, _, _)| s == source)
            || self.pending.as_ref().is_some_and(|(s, _)| s == source);
        if known {
            return;
        }
        // A source that failed is read again (the file may have been fixed): the scene asks
        // only when the preset changes.
        self.failed = None;
        let (send, receive) = std::sync::mpsc::channel();
        let job = source.clone();
        let spawned = std::thread::Builder::new()
            .name("voltf-environment".to_owned())
            .spawn(move || {
                let result = job
                    .map()
                    .map(|map| Prefiltered::new(&map))
                    .map_err(|e| e.to_string());
                // The scene may be gone: nothing to tell then.
                send.send(result).ok();
            });
        match spawned {
            Ok(_) => self.pending = Some((source.clone(), receive)),
            Err(e) => {
                self.failed = Some((source.clone(), format!("cannot start a thread: {e}")));
            }
        }
    }

    /// Picks up a finished read; `next_serial` gives it its serial number.
    pub fn poll(&mut self, next_serial: &mut u64) {
        let Some((source, receive)) = &self.pending else {
            return;
        };
        let result = match receive.try_recv() {
            Ok(result) => result,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => Err("the environment reader stopped".to_owned()),
        };
        let source = source.clone();
        self.pending = None;
        match result {
            Ok(prefiltered) => {
                if self.kept.len() == KEPT {
                    self.kept.remove(0);
                }
                self.kept
                    .push((source.clone(), *next_serial, Arc::new(prefiltered)));
                *next_serial += 1;
            }
            Err(e) => self.failed = Some((source.clone(), e)),
        }
        // A source wanted meanwhile starts now.
        let wanted = self.wanted.clone();
        if wanted.as_ref() != Some(&source) {
            self.want(wanted.as_ref());
        }
    }

    /// The wanted environment when it is ready, with its serial number.
    pub fn ready(&self) -> Option<(u64, Arc<Prefiltered>)> {
        let wanted = self.wanted.as_ref()?;
        self.kept
            .iter()
            .find(|(s, _, _)| s == wanted)
            .map(|(_, serial, p)| (*serial, Arc::clone(p)))
    }

    /// Where the wanted environment stands.
    pub fn state(&self) -> EnvironmentState {
        let Some(wanted) = &self.wanted else {
            return EnvironmentState::NotNeeded;
        };
        if self.ready().is_some() {
            EnvironmentState::Ready
        } else if let Some((_, e)) = self.failed.as_ref().filter(|(s, _)| s == wanted) {
            EnvironmentState::Failed(e.clone())
        } else {
            EnvironmentState::Pending
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use voltf_core::environment::Builtin;

    fn settle(loader: &mut EnvironmentLoader, serial: &mut u64) {
        let start = std::time::Instant::now();
        while loader.state() == EnvironmentState::Pending {
            assert!(start.elapsed().as_secs() < 60, "the read never finished");
            std::thread::sleep(std::time::Duration::from_millis(5));
            loader.poll(serial);
        }
    }

    #[test]
    fn environments_arrive_by_polling_and_are_kept() {
        let mut loader = EnvironmentLoader::default();
        let mut serial = 7;
        assert_eq!(loader.state(), EnvironmentState::NotNeeded);
        let sky = EnvironmentSource::Builtin(Builtin::Sky);
        loader.want(Some(&sky));
        settle(&mut loader, &mut serial);
        let (first, _) = loader.ready().expect("ready");
        assert_eq!(first, 7);
        let studio = EnvironmentSource::Builtin(Builtin::Studio);
        loader.want(Some(&studio));
        settle(&mut loader, &mut serial);
        // Back to the sky: kept, with its serial number.
        loader.want(Some(&sky));
        assert_eq!(loader.ready().map(|r| r.0), Some(7));
        loader.want(None);
        assert_eq!(loader.state(), EnvironmentState::NotNeeded);
        assert!(loader.ready().is_none());
    }

    #[test]
    fn a_missing_file_fails_with_its_name() {
        let mut loader = EnvironmentLoader::default();
        let mut serial = 1;
        let missing = EnvironmentSource::parse("/nonexistent/hall.hdr");
        loader.want(Some(&missing));
        settle(&mut loader, &mut serial);
        match loader.state() {
            EnvironmentState::Failed(e) => assert!(e.contains("/nonexistent/hall.hdr"), "{e}"),
            other => panic!("{other:?}"),
        }
    }
}
