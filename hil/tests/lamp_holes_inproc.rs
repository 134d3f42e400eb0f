//! The lamp-hole scenarios of the suite (`hil/scenarios/`) against the in-process native node:
//! a reset sync during a green, syncs faster than the node's steps, a bank-CD frame before the
//! node's own, leaving a flash order. Each must pass on the lamp frames, and every lamp state the
//! node handed its outputs (the in-process device drains them as a board drives its pins) must
//! keep the scenario's lamp-sequence rule set too: a late step's lamps reach the outputs only
//! through the node's lamp queue, not through its lamp frames.

use std::path::Path;

use sotl_firmware::lamp_sequence::LampRules;
use sotl_hil::device::inproc::InProcess;
use sotl_hil::player::play;
use sotl_hil::report::Verdict;
use sotl_hil::scenario::{Check, Scenario};
use sotl_hil::suite::{DeviceSpec, Options, run_scenario};

fn load(file: &str) -> Scenario {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file)).unwrap()
}

fn verdict(file: &str) -> (Verdict, Vec<String>) {
    let s = load(file);
    let r = run_scenario(&s, &DeviceSpec::InProcess, &Options::default());
    let failed =
        r.outcomes.iter().filter(|o| !o.passed).map(|o| format!("{}: {}", o.name, o.detail)).collect();
    (r.verdict(), failed)
}

/// The first lamp state handed to the outputs that breaks the scenario's lamp-sequence rule
/// set, and how many were handed out.
fn driven_lamps_check(file: &str) -> (usize, Option<String>) {
    let s = load(file);
    let timing = s
        .expectations
        .iter()
        .find_map(|e| match e.check {
            Check::LampSequence { timing } => Some(timing),
            _ => None,
        })
        .unwrap();
    let mut device = InProcess::new(&s.node.config).unwrap();
    play(&s, &mut device).unwrap();
    let mut rules = LampRules::two_groups(&timing);
    let driven = device.driven_lamps();
    let broken = driven
        .iter()
        .enumerate()
        .find_map(|(i, &l)| rules.observe_lamps(l).err().map(|v| format!("lamp state #{i} {l:?}: {v}")));
    (driven.len(), broken)
}

#[test]
fn a_reset_sync_during_green_keeps_the_lamp_sequence() {
    assert_eq!(verdict("reset-during-green.toml"), (Verdict::Pass, vec![]));
    assert_eq!(driven_lamps_check("reset-during-green.toml"), (40, None));
}

#[test]
fn syncs_faster_than_steps_keep_the_lamp_sequence() {
    assert_eq!(verdict("syncs-faster-than-steps.toml"), (Verdict::Pass, vec![]));
    assert_eq!(driven_lamps_check("syncs-faster-than-steps.toml"), (40, None));
}

#[test]
fn a_bank_cd_frame_before_the_nodes_own_is_ignored() {
    assert_eq!(verdict("bank-cd-first.toml"), (Verdict::Pass, vec![]));
    assert_eq!(driven_lamps_check("bank-cd-first.toml"), (30, None));
}

#[test]
fn leaving_a_flash_order_keeps_the_lamp_sequence() {
    assert_eq!(verdict("leaving-flash.toml"), (Verdict::Pass, vec![]));
    assert_eq!(driven_lamps_check("leaving-flash.toml"), (40, None));
}
