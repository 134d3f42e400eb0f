//! SUMO from the project's virtual environment: `tools/python-env.sh` installs PyPI's
//! `eclipse-sumo` (pinned in `tools/requirements.txt`) into `.venv/`, and `SUMO_HOME` is what
//! the package says (`import sumo; sumo.SUMO_HOME`). Nothing is looked up on the `PATH`.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::error::SumoError;

/// Environment variable naming another interpreter than the repository's `.venv/bin/python`.
pub const PYTHON_VAR: &str = "SOTL_PYTHON";

/// A SUMO installation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SumoHome {
    /// The interpreter of the virtual environment.
    pub python: PathBuf,
    /// `SUMO_HOME`.
    pub home: PathBuf,
}

impl SumoHome {
    /// The interpreter: `$SOTL_PYTHON`, else `.venv/bin/python` at the repository root.
    #[must_use]
    pub fn default_python() -> PathBuf {
        std::env::var_os(PYTHON_VAR).map_or_else(
            || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python"),
            PathBuf::from,
        )
    }

    /// Asks `python` for its SUMO.
    ///
    /// # Errors
    /// [`SumoError::NoPython`] when the interpreter does not start, [`SumoError::NoSumo`] when it
    /// or its `sumo` package is missing.
    pub fn locate(python: &Path) -> Result<SumoHome, SumoError> {
        let home = python_print(python, "import sumo; print(sumo.SUMO_HOME)")?;
        let home = PathBuf::from(home);
        let sumo = SumoHome { python: python.to_owned(), home };
        if !sumo.binary("sumo").is_file() {
            return Err(SumoError::NoSumo {
                python: python.to_owned(),
                detail: format!("{} is missing", sumo.binary("sumo").display()),
            });
        }
        Ok(sumo)
    }

    /// [`locate`](Self::locate) with [`default_python`](Self::default_python).
    ///
    /// # Errors
    /// [`SumoError::NoSumo`].
    pub fn from_venv() -> Result<SumoHome, SumoError> {
        SumoHome::locate(&SumoHome::default_python())
    }

    /// A binary of SUMO (`sumo`, `netgenerate`, `netconvert`).
    #[must_use]
    pub fn binary(&self, name: &str) -> PathBuf {
        self.home.join("bin").join(name)
    }

    /// A command for binary `name` with `SUMO_HOME` set.
    #[must_use]
    pub fn command(&self, name: &str) -> Command {
        let mut c = Command::new(self.binary(name));
        c.env("SUMO_HOME", &self.home);
        c
    }

    /// `netgenerate` for a `size` × `size` grid of `block`-metre blocks (the fringe roads as
    /// long), the arguments both generated grids start with; the caller adds its own.
    ///
    /// # Errors
    /// [`SumoError::GridSize`] for a size outside 2..=26.
    pub fn grid_command(&self, size: u8, block: f64) -> Result<Command, SumoError> {
        if !(2..=26).contains(&size) {
            return Err(SumoError::GridSize(size));
        }
        let mut cmd = self.command("netgenerate");
        cmd.args(["--grid", "--grid.number", &size.to_string()]).args([
            "--grid.length",
            &block.to_string(),
            "--grid.attach-length",
            &block.to_string(),
        ]);
        Ok(cmd)
    }

    /// The networks PyPI's `sumo-rl` ships as data (`sumo_rl/nets`), found without importing
    /// the package (its dependencies are not installed).
    ///
    /// # Errors
    /// [`SumoError::NoSumo`] when `sumo-rl` is not installed.
    pub fn sumo_rl_nets(&self) -> Result<PathBuf, SumoError> {
        let dir = python_print(
            &self.python,
            "import importlib.util as u; print(u.find_spec('sumo_rl').submodule_search_locations[0])",
        )?;
        Ok(PathBuf::from(dir).join("nets"))
    }
}

fn python_print(python: &Path, code: &str) -> Result<String, SumoError> {
    let no_sumo = |detail: String| SumoError::NoSumo { python: python.to_owned(), detail };
    let out = Command::new(python)
        .args(["-c", code])
        .output()
        .map_err(|source| SumoError::NoPython { python: python.to_owned(), source })?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(no_sumo(err.lines().last().unwrap_or("").to_owned()));
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

/// Runs `cmd` to completion; a failure keeps the last lines of its error output.
///
/// # Errors
/// [`SumoError::Tool`].
pub fn run_tool(cmd: &mut Command) -> Result<(), SumoError> {
    let command = format!("{cmd:?}");
    let out =
        cmd.output().map_err(|e| SumoError::Tool { command: command.clone(), detail: e.to_string() })?;
    if out.status.success() {
        return Ok(());
    }
    let err = String::from_utf8_lossy(&out.stderr);
    let tail: Vec<&str> = err.lines().rev().take(5).collect();
    let tail: Vec<&str> = tail.into_iter().rev().collect();
    Err(SumoError::Tool { command, detail: format!("{}: {}", out.status, tail.join(" | ")) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_command_starts_with_the_grid_arguments_and_refuses_a_size_outside_2_to_26() {
        let sumo = SumoHome { python: PathBuf::from("python3"), home: PathBuf::from("/sumo") };
        let cmd = sumo.grid_command(3, 150.0).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(cmd.get_program(), Path::new("/sumo/bin/netgenerate"));
        let args: Vec<&std::ffi::OsStr> = cmd.get_args().collect();
        let want = ["--grid", "--grid.number", "3", "--grid.length", "150", "--grid.attach-length", "150"];
        assert_eq!(args, want);
        assert!(matches!(sumo.grid_command(1, 150.0), Err(SumoError::GridSize(1))));
        assert!(matches!(sumo.grid_command(27, 150.0), Err(SumoError::GridSize(27))));
    }
}
