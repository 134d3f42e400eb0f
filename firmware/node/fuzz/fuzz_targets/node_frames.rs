//! The controller node (`sotl-firmware-node`: what every board runs) driven by arbitrary frame
//! scripts (`sotl_firmware_node::frame_script`): lock-step traffic, syncs with reset, flash and
//! end bits, early, repeated, skipped and backward syncs, detector frames of either bank and
//! kind, raw frames, clock steps, timeouts, local ticks and lamp read-back, on the paper profile
//! and monitor or on the field profile (`FieldTiming`) and its monitor. It never panics, every
//! lamp state it hands out keeps the lamp-sequence rule set (`sotl_firmware::lamp_sequence`), the
//! fail-safe's flash latches, and every frame it sends decodes, its lamp frames never showing
//! both groups permissive.
//!
//! Input: the script format of `frame_script` (6 configuration bytes, then operations); seeds
//! from `firmware/node/fuzz/node_seeds.py`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sotl_firmware_node::frame_script;

fuzz_target!(|input: &[u8]| {
    if let Err(e) = frame_script::run(input) {
        panic!("{e}");
    }
});
