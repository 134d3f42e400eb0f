//! The `node_frames` fuzz target's seed corpus (`firmware/node/fuzz/corpus/node_frames`), run as frame
//! scripts on the host: a plain `cargo test` sees what the fuzz smoke run sees on its seeds.
//! The seeds named after a lamp hole the node once had (reset during green, syncs faster than
//! steps, leaving flash) are regression tests: each failed before the node finished the
//! clearance on a reset, handed out every step's lamps and left a flash through all-red. The
//! bank-CD seed breaks no lamp rule (the hole starved B); `handed_out_lamps_defects.rs` checks it.

use sotl_firmware_node::frame_script;

fn seed(name: &str) -> Vec<u8> {
    let path = format!("{}/fuzz/corpus/node_frames/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_seeds_without_a_known_hole_keep_the_lamp_rules() {
    for name in [
        "startup_flash",
        "field_profile",
        "lockstep_loops",
        "clock_steps",
        "timeouts_and_local",
        "readback_trip",
        "pins_standalone",
        "card_faults",
    ] {
        let ran = frame_script::run(&seed(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(ran.is_some_and(|r| r.steps > 0), "{name}: configuration refused or no step");
    }
}

#[test]
fn the_reset_during_green_seed_keeps_the_lamp_rules() {
    assert_eq!(frame_script::run(&seed("reset_during_green")).map(|r| r.is_some()), Ok(true));
}

#[test]
fn the_syncs_faster_than_steps_seed_keeps_the_lamp_rules() {
    assert_eq!(frame_script::run(&seed("syncs_faster_than_steps")).map(|r| r.is_some()), Ok(true));
}

#[test]
fn the_leaving_flash_seed_keeps_the_lamp_rules() {
    assert_eq!(frame_script::run(&seed("leaving_flash")).map(|r| r.is_some()), Ok(true));
}
