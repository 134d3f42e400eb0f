//! With the `libsumo` feature: compiles the C++ shim over SUMO's libsumo
//! (`src/libsumo/shim.cpp`) and links `libsumocpp.so` with an rpath, so the binaries run
//! without `LD_LIBRARY_PATH`. Without the feature it does nothing, and the crate builds with no
//! SUMO installed.
//!
//! SUMO is found as the runs find it (`src/sumo_home.rs`): the `sumo` package of the project's
//! virtual environment (`$SOTL_PYTHON`, else `.venv/bin/python` at the repository root, asked
//! for `sumo.SUMO_HOME`), so the backend links the SUMO the TCP backend starts; else
//! `$SUMO_HOME`. The SUMO found must have `include/libsumo/libsumo.h` and
//! `lib64/libsumocpp.so` (or `lib/`); if none has, the build fails naming every place it
//! looked.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    #[cfg(feature = "libsumo")]
    libsumo::build();
}

#[cfg(feature = "libsumo")]
mod libsumo {
    use std::path::{Path, PathBuf};
    use std::process::Command;

    /// A SUMO with libsumo's headers and library.
    struct Found {
        home: PathBuf,
        include: PathBuf,
        lib: PathBuf,
    }

    pub fn build() {
        println!("cargo:rerun-if-changed=src/libsumo/shim.cpp");
        println!("cargo:rerun-if-env-changed=SOTL_PYTHON");
        println!("cargo:rerun-if-env-changed=SUMO_HOME");
        let mut looked = Vec::new();
        let found = candidates(&mut looked).into_iter().find_map(|home| check(&home, &mut looked));
        let Some(found) = found else {
            eprintln!(
                "error: the `libsumo` feature needs SUMO's libsumo (include/libsumo/libsumo.h and \
                 lib64/libsumocpp.so): run tools/python-env.sh, or set SUMO_HOME. Looked at:\n  {}",
                looked.join("\n  ")
            );
            std::process::exit(1);
        };
        cc::Build::new()
            .cpp(true)
            .std("c++17")
            .file("src/libsumo/shim.cpp")
            .include(&found.include)
            .warnings(true)
            .compile("sotl_libsumo_shim");
        println!("cargo:rustc-link-search=native={}", found.lib.display());
        println!("cargo:rustc-link-lib=dylib=sumocpp");
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", found.lib.display());
        println!("cargo:rustc-env=SOTL_LIBSUMO_HOME={}", found.home.display());
        println!("cargo:rerun-if-changed={}", found.lib.join("libsumocpp.so").display());
    }

    /// The SUMO homes to try, in order; what failed goes to `looked`.
    fn candidates(looked: &mut Vec<String>) -> Vec<PathBuf> {
        let mut homes = Vec::new();
        let python = std::env::var_os("SOTL_PYTHON").map_or_else(
            || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python"),
            PathBuf::from,
        );
        match Command::new(&python).args(["-c", "import sumo; print(sumo.SUMO_HOME)"]).output() {
            Ok(out) if out.status.success() => {
                homes.push(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()));
            }
            Ok(out) => looked.push(format!(
                "{}: no `sumo` package ({})",
                python.display(),
                String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or("")
            )),
            Err(e) => looked.push(format!("{}: {e}", python.display())),
        }
        match std::env::var_os("SUMO_HOME") {
            Some(home) => homes.push(PathBuf::from(home)),
            None => looked.push("$SUMO_HOME: not set".to_owned()),
        }
        homes
    }

    /// `home` if it has libsumo's header and library; else what is missing goes to `looked`.
    fn check(home: &Path, looked: &mut Vec<String>) -> Option<Found> {
        let include = home.join("include");
        let header = include.join("libsumo/libsumo.h");
        if !header.is_file() {
            looked.push(format!("{}: missing", header.display()));
            return None;
        }
        for dir in ["lib64", "lib"] {
            let lib = home.join(dir);
            if lib.join("libsumocpp.so").is_file() {
                let home = home.canonicalize().unwrap_or_else(|_| home.to_owned());
                let lib = lib.canonicalize().unwrap_or(lib);
                return Some(Found { home, include, lib });
            }
            looked.push(format!("{}: missing", lib.join("libsumocpp.so").display()));
        }
        None
    }
}
