//! The real workbench window: `voltf` opens an eframe window on an X display (Xvfb in CI),
//! loads the sample, shows its histograms and a GPU viewport frame (the smoke exit waits for
//! the bridge to report a frame the GPU finished), and exits cleanly, writing its session; a
//! volume that cannot be opened closes the window through eframe too (session written) and
//! exits with the one-line error and code 1.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::io::Read as _;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use voltf_tests::gpu::{gpu_required, loud_skip_notice};

/// Whether a display is there; without one (and without `VOLTF_REQUIRE_GPU=1`) the window
/// tests skip loudly.
fn have_display() -> bool {
    if std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some() {
        return true;
    }
    assert!(
        !gpu_required(),
        "VOLTF_REQUIRE_GPU=1 but no DISPLAY: start Xvfb (see .ci/run)"
    );
    loud_skip_notice(
        "\n==============================================================\n\
         SKIPPING WINDOW TEST: no DISPLAY. Run under Xvfb to test the window.\n\
         ==============================================================\n",
    );
    false
}

/// Runs the window in smoke-exit mode on `volume` with its session in `config`: the exit
/// status and stderr.
fn smoke_run(volume: &str, config: &std::path::Path) -> (std::process::ExitStatus, String) {
    smoke_run_with(&[volume], config)
}

/// [`smoke_run`] with the command line `args`.
fn smoke_run_with(args: &[&str], config: &std::path::Path) -> (std::process::ExitStatus, String) {
    let volume = args.join(" ");
    let mut child = Command::new(voltf_tests::voltf_exe!())
        .args(args)
        .env("VOLTF_SMOKE_EXIT", "1")
        .env("VOLTF_CONFIG_DIR", config)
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
            panic!("the window did not finish with {volume} within 180 s");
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
    (status, stderr)
}

#[test]
fn window_opens_on_the_sample_and_closes() {
    if !have_display() {
        return;
    }
    let config = tempfile::tempdir().unwrap();
    let (status, stderr) = smoke_run("sample:phantom?size=32", config.path());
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

#[test]
fn a_volume_that_cannot_open_fails_with_one_line_and_a_saved_session() {
    if !have_display() {
        return;
    }
    let config = tempfile::tempdir().unwrap();
    let missing = config.path().join("missing.nrrd");
    let (status, stderr) = smoke_run(missing.to_str().unwrap(), config.path());
    assert_eq!(status.code(), Some(1), "{stderr}");
    let error = stderr
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("no error line in {stderr:?}"));
    assert!(error.contains("missing.nrrd"), "{error}");
    // Closed through eframe, so the session was saved on the way out.
    let session = std::fs::read_to_string(config.path().join("session.json")).unwrap();
    let session: serde_json::Value = serde_json::from_str(&session).unwrap();
    assert_eq!(session["clean_exit"], true, "{session}");
}

/// `voltf VOLUME --preset FILE` opens the window with that preset (here Slicer's
/// `.vp.json`): the session written on the way out holds exactly what `voltf preset show`
/// reads from the file. A preset that cannot be read is the command line's one-line error,
/// before any window.
#[test]
fn the_command_lines_preset_is_the_one_shown() {
    if !have_display() {
        return;
    }
    let preset = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/presets/slicer-volume-property.vp.json"
    );
    let config = tempfile::tempdir().unwrap();
    let (status, stderr) = smoke_run_with(
        &["sample:phantom?size=32", "--preset", preset],
        config.path(),
    );
    assert!(status.success(), "voltf exited with {status}: {stderr}");
    let session = std::fs::read_to_string(config.path().join("session.json")).unwrap();
    let session: serde_json::Value = serde_json::from_str(&session).unwrap();
    let shown: serde_json::Value =
        serde_json::from_str(session["preset_json"].as_str().unwrap()).unwrap();
    let show = Command::new(voltf_tests::voltf_exe!())
        .args(["preset", "show", preset])
        .output()
        .unwrap();
    assert!(show.status.success());
    let read: serde_json::Value = serde_json::from_slice(&show.stdout).unwrap();
    assert_eq!(shown, read);
    assert_eq!(session["preset_dirty"], false, "{session}");

    let missing = config.path().join("missing.vp.json");
    let bad = tempfile::tempdir().unwrap();
    let (status, stderr) = smoke_run_with(
        &[
            "sample:phantom?size=32",
            "--preset",
            missing.to_str().unwrap(),
        ],
        bad.path(),
    );
    assert_eq!(status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains("missing.vp.json"),
        "{stderr}"
    );
    assert!(
        !bad.path().join("session.json").exists(),
        "a window opened for a preset that cannot be read"
    );
}
