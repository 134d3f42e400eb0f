//! Parsing and checking scenario files: the typed errors.
