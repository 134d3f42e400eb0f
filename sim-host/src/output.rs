//! Output paths checked before a run starts, so that a run of minutes never ends in "cannot
//! write" with its results lost.

use std::fs::OpenOptions;
use std::path::Path;

use sotl_grid::ConfigError;

/// Checks that the file `path` can be created or written, without changing it: it is opened for
/// appending (an existing file keeps its bytes) and removed again when it did not exist.
///
/// # Errors
/// [`ConfigError::Unwritable`] naming `flag` and `path`.
pub fn check_file(flag: &'static str, path: &Path) -> Result<(), ConfigError> {
    let existed = path.exists();
    let unwritable = |source| ConfigError::Unwritable { flag, path: path.to_owned(), source };
    if path.is_dir() {
        return Err(unwritable(std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a directory")));
    }
    OpenOptions::new().append(true).create(true).open(path).map_err(unwritable)?;
    if !existed {
        std::fs::remove_file(path).map_err(unwritable)?;
    }
    Ok(())
}

/// Creates the directory `dir` (and its parents) and checks that `file` can be written in it.
///
/// # Errors
/// [`ConfigError::Unwritable`] naming `flag` and the path that failed.
pub fn check_dir(flag: &'static str, dir: &Path, file: &str) -> Result<(), ConfigError> {
    std::fs::create_dir_all(dir).map_err(|source| ConfigError::Unwritable {
        flag,
        path: dir.to_owned(),
        source,
    })?;
    check_file(flag, &dir.join(file))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_in_a_missing_directory_is_refused_with_its_flag_and_path() {
        let e = check_file("--series", Path::new("/nonexistent-sotl-dir/s.csv")).unwrap_err();
        assert!(e.to_string().contains("--series /nonexistent-sotl-dir/s.csv"), "{e}");
    }

    #[test]
    fn checking_an_existing_file_keeps_its_bytes_and_a_new_one_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("sotl-output-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let old = dir.join("old.csv");
        std::fs::write(&old, b"kept").unwrap();
        check_file("--series", &old).unwrap();
        assert_eq!(std::fs::read(&old).unwrap(), b"kept");
        let new = dir.join("new.csv");
        check_file("--series", &new).unwrap();
        assert!(!new.exists());
        assert!(check_file("--series", &dir).is_err(), "a directory is no file");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
