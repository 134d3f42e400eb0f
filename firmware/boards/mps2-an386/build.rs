//! Links the board the embassy board-example way and compiles its site in, both with
//! `sotl-board-build` (`firmware/board-build`): `memory.x` where the linker finds it, cortex-m-rt's
//! `link.x` and defmt's `defmt.x`; the site file `SOTL_SITE` (default
//! `firmware/sites/four-phase.toml`) validated (a file that does not validate fails the build,
//! naming the file and line) and written as Rust to `OUT_DIR/site.rs`, which `src/site.rs`
//! includes: the board never starts without a site.

fn main() -> Result<(), sotl_board_build::BuildError> {
    sotl_board_build::link_cortex_m(include_bytes!("memory.x"))?;
    sotl_board_build::compile_site()
}
