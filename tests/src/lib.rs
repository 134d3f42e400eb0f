//! sotl-tests: cross-crate tests, in `tests/`.
//!
//! - `bus_identity`: the simulator over the in-process virtual bus (every intersection's
//!   `sotl-firmware-node` node behind the protocol) gives byte-identical results to the direct
//!   path: summaries, per-tick series and `results.csv`, for every method, several seeds, zone
//!   counts and loop presence, faulty intersections and the reset experiment.
//! - `bus_faults`: frame loss and node restarts on the virtual bus: the grid runs on, no
//!   conflicting greens, the degradation is counted.
//! - `bus_candump`: the traffic of a run as a candump log, decoded with the DBC, agrees with
//!   the protocol's own decoder.
//!
//! The SocketCAN tier (separate `sotl-node` processes on vcan0 in a VM, can-utils and cantools
//! interop) is `tools/sil-vm.sh`, not plain `cargo test`.
