//! Where the real test files live.

use std::path::PathBuf;

/// `shared/data` beside the repository (real files with their provenance in its README).
pub fn shared_data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data")
}

/// A file in `shared/data`; panics with a clear message when it is missing, since the tests
/// that use it would otherwise prove nothing.
pub fn shared_file(name: &str) -> PathBuf {
    let path = shared_data().join(name);
    assert!(
        path.exists(),
        "test data {} is missing: shared/ must sit beside the repository",
        path.display()
    );
    path
}

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}
