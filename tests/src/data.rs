//! Where the real test files live: `tests/data/` inside the repository (provenance and licences
//! in its README).

use std::path::PathBuf;

/// The repository's `tests/data` folder.
pub fn test_data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data")
}

/// A file in `tests/data`; panics with a clear message when it is missing, since the tests
/// that use it would otherwise prove nothing.
pub fn test_file(name: &str) -> PathBuf {
    let path = test_data().join(name);
    assert!(
        path.exists(),
        "test data {} is missing from the repository",
        path.display()
    );
    path
}

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}
