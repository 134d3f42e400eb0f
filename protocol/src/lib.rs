//! sotl-protocol (filled by a later issue).
