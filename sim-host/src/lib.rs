//! sotl-sim (filled by a later issue).
