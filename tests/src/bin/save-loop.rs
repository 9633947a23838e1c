//! Saves two versions of a file in turn, forever, through voltf's one atomic write (the one
//! the session autosave, preset saves and exports use), so a test can kill it at any moment
//! and check what is on disk: `save-loop PATH`.

use std::path::PathBuf;

fn main() -> std::process::ExitCode {
    let Some(path) = std::env::args_os().nth(1).map(PathBuf::from) else {
        return std::process::ExitCode::from(2);
    };
    let versions = voltf_tests::atomic::versions();
    let mut k = 0;
    loop {
        if voltf_core::atomic_write::write_bytes(&path, &versions[k]).is_err() {
            return std::process::ExitCode::FAILURE;
        }
        k ^= 1;
    }
}
