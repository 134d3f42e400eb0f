#!/usr/bin/env bash
# The SocketCAN tier: builds the static (musl) check binary of sotl-bus, boots the vcan VM
# (tools/vcan-vm.sh), runs tools/vm/bus-check.sh inside it (SocketCAN backend on vcan0, cansend
# injecting, candump -L capturing), then on the host: parses the captured logs with sotl-bus's
# own candump parser, decodes the captured catalogue traffic with sotl-protocol, and has python
# cantools decode the same log with protocol/sotl.dbc (protocol/tools/check_dbc.py): cantools
# must agree with the encoder's values and with the project's decoder. Needs root only to
# install missing Debian packages (tools/install-deps.sh); installs cantools with pip if missing.
#
#   tools/test-vcan.sh            exit 0 iff everything passed
#
# Env: CARGO_TARGET_DIR (default <repo>/target), VM_WORK, VM_TIMEOUT (see tools/vcan-vm.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
VM_WORK=${VM_WORK:-$ROOT/work/vm}
export VM_WORK
t0=$(date +%s)

cargo build --release --locked -q -p sotl-bus --features _vcan-check --bin sotl-bus-vcan-check \
  --target x86_64-unknown-linux-musl
BIN=$TARGET_DIR/x86_64-unknown-linux-musl/release/sotl-bus-vcan-check
echo "test-vcan: built $(basename "$BIN") in $(( $(date +%s) - t0 ))s"

# catalogue traffic from the protocol's encoder: 10 ticks of 100 nodes, with the signal values
mkdir -p "$VM_WORK"
cargo run --locked -q -p sotl-protocol --example candump_log -- --ticks 10 --nodes 100 --seed 7 \
  --out "$VM_WORK/protocol.log" --expect "$VM_WORK/protocol.expect"

OUT=$VM_WORK/results
tools/vcan-vm.sh -b "$BIN" -f "$VM_WORK/protocol.log:/t/protocol.log" -s tools/vm/bus-check.sh -o "$OUT"
R=$OUT/bus-check

# On the host: our parser reads what can-utils' candump wrote in the VM ...
"$BIN" verify "$R/candump.log" "$R/own.log"
"$BIN" decode-protocol "$VM_WORK/protocol.log" "$R/candump-protocol.log" "$VM_WORK/decoded.expect"
# ... and python cantools decodes the captured log with the DBC: it must agree with the values the
# encoder put in and with what the project's decoder read out.
PY=$(bash tools/python-env.sh)  # pinned cantools in the project's .venv
"$PY" protocol/tools/check_dbc.py --quiet "$R/candump-protocol.log" --expect "$VM_WORK/protocol.expect"
"$PY" protocol/tools/check_dbc.py --quiet "$R/candump-protocol.log" --expect "$VM_WORK/decoded.expect"
echo "test-vcan: 1 passed, 0 failed (SocketCAN on vcan0 in the VM, $(( $(date +%s) - t0 ))s)"
