//! Reads and validates site files and prints what each holds, or the first error with its line.
//!
//! `cargo run -p sotl-site-file --example check_site -- firmware/sites/*.toml`

use std::path::Path;
use std::process::ExitCode;

use sotl_firmware::site::{Conflict, GroupId};

fn main() -> ExitCode {
    let mut failed = false;
    for arg in std::env::args().skip(1) {
        match sotl_site_file::read_path(Path::new(&arg)) {
            Ok(site) => {
                let i = &site.intersection;
                let n = i.groups().len();
                let pairs = |kind| {
                    (0..n)
                        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
                        .filter(|(a, b)| i.conflict(GroupId(*a as u8), GroupId(*b as u8)) == Some(kind))
                        .count()
                };
                println!(
                    "{arg}: site `{}` valid: {n} groups, {} phases, {} loops, {} forbidden and {} permissive pairs, tick {} ms",
                    site.name,
                    i.phases().len(),
                    i.detectors().len(),
                    pairs(Conflict::Forbidden),
                    pairs(Conflict::Permissive),
                    i.tick().millis(),
                );
            }
            Err(e) => {
                failed = true;
                eprintln!("{e}");
            }
        }
    }
    if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}
