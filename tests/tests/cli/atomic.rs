//! Saves stay atomic when the process dies mid-write: a child saves two versions of a file in
//! turn through voltf's atomic write (`save-loop`) and is killed (SIGKILL) at pseudo-random
//! moments; after every kill the file on disk is one of the two versions, complete.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::process::Command;
use std::time::{Duration, Instant};

use voltf_tests::atomic::versions;

#[test]
fn a_save_killed_at_any_moment_leaves_the_old_or_the_new_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("preset.json");
    let [a, b] = versions();
    let mut state = 0x9E37_79B9_u32;
    let mut seen = [0usize; 2];
    for round in 0..40 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_save-loop"))
            .arg(&path)
            .spawn()
            .unwrap();
        // Wait until a first version exists, then a pseudo-random 1–40 ms more.
        let start = Instant::now();
        while !path.exists() && start.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(1));
        }
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        std::thread::sleep(Duration::from_millis(u64::from(1 + state % 40)));
        child.kill().unwrap();
        child.wait().unwrap();
        let on_disk = std::fs::read(&path).unwrap();
        if on_disk == a {
            seen[0] += 1;
        } else if on_disk == b {
            seen[1] += 1;
        } else {
            panic!(
                "round {round}: a torn file of {} bytes starting {:?}",
                on_disk.len(),
                &on_disk[..on_disk.len().min(8)]
            );
        }
    }
    assert_eq!(seen[0] + seen[1], 40);
}
