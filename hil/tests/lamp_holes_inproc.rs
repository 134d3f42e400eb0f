//! The lamp-hole scenarios (`hil/scenarios/lamp-holes/`) against the in-process native node:
//! a reset sync during a green, syncs faster than the node's steps, a bank-CD frame before the
//! node's own, leaving a flash order. Each must pass; they join the suite in `hil/scenarios/`
//! once the node keeps them. The syncs-faster-than-steps one passes already: the harness sees
//! the lamp frames, which the node sends for every step; the lamps it hands its outputs are
//! checked by `sotl-board-node`'s frame-script tests.

use std::path::Path;

use sotl_hil::report::Verdict;
use sotl_hil::scenario::Scenario;
use sotl_hil::suite::{DeviceSpec, Options, run_scenario};

fn verdict(file: &str) -> (Verdict, Vec<String>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/lamp-holes").join(file);
    let s = Scenario::load(&path).unwrap();
    let r = run_scenario(&s, &DeviceSpec::InProcess, &Options::default());
    let failed =
        r.outcomes.iter().filter(|o| !o.passed).map(|o| format!("{}: {}", o.name, o.detail)).collect();
    (r.verdict(), failed)
}

#[test]
fn a_reset_sync_during_green_keeps_the_lamp_sequence() {
    assert_eq!(verdict("reset-during-green.toml"), (Verdict::Pass, vec![]));
}

#[test]
fn syncs_faster_than_steps_keep_the_lamp_sequence() {
    assert_eq!(verdict("syncs-faster-than-steps.toml"), (Verdict::Pass, vec![]));
}

#[test]
fn a_bank_cd_frame_before_the_nodes_own_is_ignored() {
    assert_eq!(verdict("bank-cd-first.toml"), (Verdict::Pass, vec![]));
}

#[test]
fn leaving_a_flash_order_keeps_the_lamp_sequence() {
    assert_eq!(verdict("leaving-flash.toml"), (Verdict::Pass, vec![]));
}
