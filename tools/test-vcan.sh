#!/usr/bin/env bash
# The SocketCAN tier: builds the static (musl) check binary of sotl-bus, boots the vcan VM
# (tools/vcan-vm.sh), runs tools/vm/bus-check.sh inside it (SocketCAN backend on vcan0, cansend
# injecting, candump -L capturing), then parses the captured log on the host with sotl-bus's own
# candump parser. Needs root only to install missing Debian packages (tools/install-deps.sh).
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

OUT=$VM_WORK/results
tools/vcan-vm.sh -b "$BIN" -s tools/vm/bus-check.sh -o "$OUT"

# On the host: our parser reads what can-utils' candump wrote in the VM.
"$BIN" verify "$OUT/bus-check/candump.log" "$OUT/bus-check/own.log"
echo "test-vcan: 1 passed, 0 failed (SocketCAN on vcan0 in the VM, $(( $(date +%s) - t0 ))s)"
