//! [`LibsumoError`]: why the libsumo backend (SUMO in this process, `src/libsumo/`) failed.
//! Compiled with or without the `libsumo` feature, so `--backend libsumo` on a build without it
//! is a typed error too.

use std::path::PathBuf;

/// A failure of the libsumo backend.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LibsumoError {
    /// This `sotl-sumo` was built without the `libsumo` feature.
    #[error(
        "--backend libsumo: this sotl-sumo was built without libsumo (cargo build -p sotl-sumo --features libsumo)"
    )]
    NotBuilt,
    /// libsumo holds one simulation per process, and one is open.
    #[error(
        "libsumo runs one simulation per process, and another is open: close it first (runs in one process go one after the other)"
    )]
    Busy,
    /// The run's SUMO is not the one libsumo was linked from.
    #[error(
        "libsumo was linked from the SUMO at {linked}, this run's SUMO is {run}: rebuild with that SUMO (SOTL_PYTHON) or use --backend tcp"
    )]
    OtherSumo {
        /// `SUMO_HOME` of the linked library.
        linked: PathBuf,
        /// `SUMO_HOME` of the run.
        run: PathBuf,
    },
    /// SUMO threw: its message.
    #[error("libsumo {call}: {message}")]
    Call {
        /// The libsumo function.
        call: &'static str,
        /// SUMO's message.
        message: String,
    },
    /// SUMO answered a value no loop or lane can have.
    #[error("libsumo: {what} of `{id}` is {value}")]
    Value {
        /// The variable.
        what: &'static str,
        /// The loop or lane.
        id: String,
        /// The value.
        value: f64,
    },
    /// A table of reads used with the wrong simulation or buffer.
    #[error("libsumo: {0}")]
    Table(String),
}
