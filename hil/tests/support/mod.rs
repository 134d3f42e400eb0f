//! Helpers shared by the integration tests (a directory, so cargo does not build it as a test).

use std::path::{Path, PathBuf};

/// The suite's scenario files (`hil/scenarios/*.toml`), in name order.
pub fn suite_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}
