//! egui_kittest tests of the workbench: loading, the document, the editors and panels, their
//! snapshots, the GPU viewport, compare mode, the session and the whole-window snapshot (one
//! test binary; `support` holds the shared harness helpers).

mod app_support;
mod balance;
mod channels;
mod compare;
mod dock;
mod document;
mod editors;
// The fault-injecting server of voltf-core's remote-store tests.
#[path = "../../../core/tests/all/fault_server.rs"]
#[expect(dead_code, reason = "the workbench tests use some of its faults")]
mod fault_server;
mod flaky_server;
mod idle;
mod labels;
mod library;
mod loading;
mod pane_backgrounds;
mod panels;
mod probe;
mod progressive;
mod session;
mod snapshots;
mod soak;
mod stand_in;
mod support;
mod viewport;
mod workbench_snapshot;
