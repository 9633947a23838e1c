//! The real workbench window: `voltf` opens an eframe window on an X display (Xvfb in CI),
//! loads the sample, shows its histograms, and exits cleanly.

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
    let mut child = Command::new(voltf_tests::voltf_exe!())
        .arg("sample:phantom?size=32")
        .env("VOLTF_SMOKE_EXIT", "1")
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
}
