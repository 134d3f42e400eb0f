//! # sotl-board-build: what the board packages' build scripts share
//!
//! Both boards (`firmware/boards/stm32f405`, `firmware/boards/mps2-an386`) are linked the same
//! way (the embassy board-example layout) and compile the same kind of site in; their
//! `build.rs` call these two functions and keep only what is their own (the STM32 board's
//! build-time settings).
//!
//! - [`link_cortex_m`]: the board's `memory.x` put where the linker finds it, and the binaries
//!   linked with cortex-m-rt's `link.x` and defmt's `defmt.x`;
//! - [`compile_site`]: the site file `SOTL_SITE` (default `firmware/sites/four-phase.toml`)
//!   read and validated with `sotl-site-file` and written as Rust to `OUT_DIR/site.rs`
//!   (`sotl_site_file::codegen`), which the board's `src/site.rs` includes. A file that does not
//!   validate fails the build naming the file and line: a board never starts without a site.
//!
//! A host crate, used only as a build-dependency: nothing of it reaches a board's binary.

use std::fmt;
use std::path::{Path, PathBuf};

/// Why a board's build script failed. Its `Debug` form (what cargo shows of a build script's
/// `Err`) is the message followed by each cause the message before it does not already end
/// with.
#[derive(thiserror::Error)]
#[non_exhaustive]
pub enum BuildError {
    /// A variable cargo sets for build scripts is missing.
    #[error("{0} unset: run by cargo as a build script")]
    Env(&'static str),
    /// A generated file could not be written.
    #[error("cannot write {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The site file does not read or validate.
    #[error("SOTL_SITE")]
    Site(#[from] sotl_site_file::ReadError),
}

impl fmt::Debug for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut text = self.to_string();
        let mut cause = std::error::Error::source(self);
        while let Some(c) = cause {
            let line = c.to_string();
            if !text.ends_with(&line) {
                text = format!("{text}: {line}");
            }
            cause = c.source();
        }
        f.write_str(&text)
    }
}

/// The site compiled in when `SOTL_SITE` is not set.
#[must_use]
pub fn default_site() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../sites/four-phase.toml")
}

/// Cargo's `OUT_DIR` for this build script.
///
/// # Errors
/// [`BuildError::Env`] outside a build script.
pub fn out_dir() -> Result<PathBuf, BuildError> {
    std::env::var_os("OUT_DIR").map(PathBuf::from).ok_or(BuildError::Env("OUT_DIR"))
}

/// Writes `memory_x` (the board's memory map, `include_bytes!("memory.x")`) to `OUT_DIR`, puts
/// `OUT_DIR` on the linker's search path, and links every binary with `--nmagic` (flip-link's
/// layout), cortex-m-rt's `link.x` and defmt's `defmt.x`.
///
/// # Errors
/// [`BuildError::Env`] outside a build script, [`BuildError::Write`] when `memory.x` cannot be
/// written.
pub fn link_cortex_m(memory_x: &[u8]) -> Result<(), BuildError> {
    let out = out_dir()?;
    write(&out.join("memory.x"), memory_x)?;
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-link-arg-bins=--nmagic");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
    Ok(())
}

/// Reads and validates the site file `SOTL_SITE` ([`default_site`] when unset) and writes it
/// as Rust to `OUT_DIR/site.rs`; the build reruns when the variable or the file changes.
///
/// # Errors
/// [`BuildError::Site`] naming the file (and line) that does not read or validate,
/// [`BuildError::Env`] outside a build script, [`BuildError::Write`].
pub fn compile_site() -> Result<(), BuildError> {
    println!("cargo:rerun-if-env-changed=SOTL_SITE");
    let site = std::env::var_os("SOTL_SITE").map_or_else(default_site, PathBuf::from);
    println!("cargo:rerun-if-changed={}", site.display());
    let source = site_source(&site)?;
    write(&out_dir()?.join("site.rs"), source.as_bytes())
}

/// The Rust source of the site file at `path`.
///
/// # Errors
/// [`BuildError::Site`] when it does not read or validate.
pub fn site_source(path: &Path) -> Result<String, BuildError> {
    let file = sotl_site_file::read_path(path)?;
    Ok(sotl_site_file::codegen::rust_source(&file))
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), BuildError> {
    std::fs::write(path, bytes).map_err(|source| BuildError::Write { path: path.to_owned(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_site_compiles_to_rust() {
        let source = site_source(&default_site()).unwrap_or_else(|e| panic!("{e:?}"));
        assert!(source.contains("pub const NAME"), "{source}");
    }

    #[test]
    fn a_missing_site_file_fails_naming_the_variable_and_the_file() {
        let missing = default_site().with_file_name("no-such-site.toml");
        let e = site_source(&missing).err().map(|e| format!("{e:?}")).unwrap_or_default();
        assert!(e.starts_with("SOTL_SITE: cannot read site file "), "{e}");
        assert!(e.contains("no-such-site.toml"), "{e}");
    }
}
