//! sotl-hil (filled by a later issue).
