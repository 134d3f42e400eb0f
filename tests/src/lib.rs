//! sotl-tests (filled by a later issue).
