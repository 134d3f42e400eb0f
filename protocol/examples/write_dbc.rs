//! Rewrites `protocol/sotl.dbc` from `protocol/catalogue.dbc`: the catalogue, then every
//! node-addressed message at every node id (`sotl_protocol::dbc_every_node`).
//!
//! ```text
//! cargo run -p sotl-protocol --example write_dbc            # rewrites protocol/sotl.dbc
//! cargo run -p sotl-protocol --example write_dbc -- OUT.dbc # writes elsewhere
//! ```
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let catalogue_path = dir.join("catalogue.dbc");
    let out = std::env::args_os().nth(1).map_or_else(|| dir.join("sotl.dbc"), PathBuf::from);
    let catalogue =
        std::fs::read_to_string(&catalogue_path).map_err(|e| format!("{}: {e}", catalogue_path.display()))?;
    let mut text = String::new();
    sotl_protocol::dbc_every_node::write_every_node(&catalogue, &mut text)?;
    std::fs::write(&out, text).map_err(|e| format!("{}: {e}", out.display()))?;
    eprintln!("write_dbc: {}", out.display());
    Ok(())
}
