//! Helpers shared by the integration tests (a directory, so cargo does not build it as a test).
#![allow(dead_code, unused_imports, missing_docs)]

pub mod lamp_sequence;
pub mod sites;
pub mod strategies;
pub mod timeline;
