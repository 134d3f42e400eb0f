//! sotl-bus (filled by issue 4).
