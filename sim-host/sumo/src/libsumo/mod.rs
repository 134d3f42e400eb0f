//! SUMO in this process through libsumo, its C++ API (the `libsumo` feature): a C++ shim
//! (`shim.cpp`, compiled by `build.rs`) behind [`session::Session`], the crate's one module
//! with `unsafe`, and [`stepping::LibsumoStepping`], a run's stepping on it. No socket and no
//! TraCI encoding: a step is a few calls, and each loop read a function call inside SUMO.
//!
//! libsumo holds one simulation per process; runs in one process (`compare`, `bench`) go one
//! after the other, each closing before the next starts.

pub mod session;
pub mod stepping;

/// `SUMO_HOME` of the SUMO whose `libsumocpp.so` this binary is linked to (build.rs).
pub const LINKED_SUMO_HOME: &str = env!("SOTL_LIBSUMO_HOME");
