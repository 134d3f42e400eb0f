//! Why a site file was refused. Every variant but [`SiteFileError::Syntax`] names the line and the
//! item at fault; a syntax error's message (from the `toml` crate) names its line and column.

use std::path::PathBuf;

use sotl_firmware::site::SiteError;

/// A site file that cannot be read into a valid site.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SiteFileError {
    /// Not TOML, or not the site-file layout (an unknown field, a missing one, a wrong type).
    #[error("{source}")]
    Syntax {
        /// The line of the error, when the parser names a position.
        line: Option<usize>,
        /// The parser's error (its message shows the line and column); boxed, as it is large.
        #[source]
        source: Box<toml::de::Error>,
    },
    /// A name that no group (phase, loop) of the file has.
    #[error("line {line}: {used_by} names {what} `{name}`, which the file does not define")]
    UnknownName {
        /// The line of the use.
        line: usize,
        /// What kind of item was named: `group`.
        what: &'static str,
        /// The name.
        name: String,
        /// The item that uses it.
        used_by: String,
    },
    /// Two items of the same kind with one name.
    #[error("line {line}: {what} `{name}` is defined twice (first on line {first})")]
    DuplicateName {
        /// The line of the second definition.
        line: usize,
        /// The line of the first.
        first: usize,
        /// `group`, `phase` or `loop`.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A field that is wrong on its own: an unknown keyword, a negative time, a time finer than
    /// a millisecond, a field given to the wrong kind of item, a field missing for its kind.
    #[error("line {line}: {item}: `{field}` {reason}")]
    BadField {
        /// The line of the field (or of the item, for a missing field).
        line: usize,
        /// The item: ``group `N_T` ``.
        item: String,
        /// The field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The site breaks a rule of the site model ([`SiteError`]).
    #[error("line {line}: {item}: {source}")]
    Invalid {
        /// The line of the value that breaks the rule.
        line: usize,
        /// The items involved, by name.
        item: String,
        /// The rule, as the firmware names it.
        #[source]
        source: SiteError,
    },
}

impl SiteFileError {
    /// The line the error names (`None` for a syntax error without a position).
    #[must_use]
    pub fn line(&self) -> Option<usize> {
        match self {
            SiteFileError::Syntax { line, .. } => *line,
            SiteFileError::UnknownName { line, .. }
            | SiteFileError::DuplicateName { line, .. }
            | SiteFileError::BadField { line, .. }
            | SiteFileError::Invalid { line, .. } => Some(*line),
        }
    }

    /// The site-model rule broken, for an [`SiteFileError::Invalid`] error.
    #[must_use]
    pub fn site_error(&self) -> Option<SiteError> {
        match self {
            SiteFileError::Invalid { source, .. } => Some(*source),
            _ => None,
        }
    }
}

/// A site file on disk that cannot be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file cannot be opened or read.
    #[error("cannot read site file {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file's text is not a valid site.
    #[error("site file {path}: {source}")]
    Site {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: SiteFileError,
    },
}
