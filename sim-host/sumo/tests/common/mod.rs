//! What the tests against real SUMO share: the SUMO of the project's virtual environment, and
//! a fresh scratch folder per test binary and process.

use std::path::PathBuf;

use sotl_sumo::sumo_home::SumoHome;

/// The virtual environment's SUMO, or `None` after saying loudly that `test` is skipped.
pub fn sumo(test: &str) -> Option<SumoHome> {
    match SumoHome::from_venv() {
        Ok(s) => Some(s),
        Err(e) => {
            eprintln!("\n*** SKIPPED {test}: {e} ***\n");
            None
        }
    }
}

/// An empty folder `name` in the temporary directory, named after the test binary and process.
pub fn scratch(name: &str) -> PathBuf {
    let binary = env!("CARGO_CRATE_NAME");
    let dir = std::env::temp_dir().join(format!("sotl-sumo-{binary}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}
