//! The real workbench window: `voltf` opens an eframe window on an X display (Xvfb in CI),
//! loads the sample, shows its histograms and a GPU viewport frame (the smoke exit waits for
//! the bridge to report a frame the GPU finished), and exits cleanly, writing its session.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::io::Read as _;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use voltf_tests::gpu::gpu_required;

#[test]
fn window_opens_on_the_sample_and_closes() {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        assert!(
            !gpu_required(),
            "VOLTF_REQUIRE_GPU=1 but no DISPLAY: start Xvfb (see .ci/run)"
        );
        eprintln!(
            "\n==============================================================\n\
             SKIPPING WINDOW TEST: no DISPLAY. Run under Xvfb to test the window.\n\
             ==============================================================\n"
        );
        return;
    }
    let config = tempfile::tempdir().unwrap();
    let mut child = Command::new(voltf_tests::voltf_exe!())
        .arg("sample:phantom?size=32")
        .env("VOLTF_SMOKE_EXIT", "1")
        .env("VOLTF_CONFIG_DIR", config.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cannot start voltf");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > Duration::from_mins(3) {
            let _ = child.kill();
            panic!("the window did not load the sample and close within 180 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert!(
        status.success(),
        "voltf window exited with {status}: {stderr}"
    );
    // The session was written on the way out, marked clean, with the volume.
    let session = std::fs::read_to_string(config.path().join("session.json")).unwrap();
    let session: serde_json::Value = serde_json::from_str(&session).unwrap();
    assert_eq!(session["clean_exit"], true, "{session}");
    assert_eq!(session["volume"], "sample:phantom?size=32", "{session}");
}
