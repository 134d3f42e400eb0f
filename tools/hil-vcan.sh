#!/usr/bin/env bash
# The HIL suite over real SocketCAN: the harness's SocketCAN adapter (--device socketcan:vcan0)
# against the native node served on vcan0 by `sotl-hil serve` (a stand-in for sotl-node), one
# fresh node per scenario, inside the vcan VM (tools/vcan-vm.sh: this machine's kernel has no
# CAN). Passes when the run passes (the must-fail scenario failing as intended) and its verdict
# list equals the in-process run's on the host.
#
#   tools/hil-vcan.sh [SCENARIO...]      default: every hil/scenarios/*.toml
#
# Writes ${SOTL_HIL_OUT:-target/hil}/vcan.xml, vcan.tsv, vcan-inproc.tsv, vcan-run.log.
# Env: CARGO_TARGET_DIR, VM_WORK, VM_TIMEOUT (see tools/vcan-vm.sh).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
t0=$(date +%s)
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
OUT=${SOTL_HIL_OUT:-$ROOT/target/hil}
export VM_WORK=${VM_WORK:-$ROOT/work/vm}
if (($#)); then scenarios=("$@"); else scenarios=("$ROOT"/hil/scenarios/*.toml); fi

echo "hil-vcan: building sotl-hil (static, musl)"
cargo build --release --quiet -p sotl-hil --target x86_64-unknown-linux-musl
BIN=$TARGET/x86_64-unknown-linux-musl/release/sotl-hil
mkdir -p "$OUT"

files=()
for s in "${scenarios[@]}"; do files+=(-f "$s:/t/scenarios/$(basename "$s")"); done
RESULTS=$VM_WORK/hil-results
# Inside the VM: the suite against a node served on vcan0, one per scenario.
bash tools/vcan-vm.sh -b "$BIN" "${files[@]}" -o "$RESULTS" -c '
mkdir -p "$OUT"
rc=0
sotl-hil run --device socketcan:vcan0 \
  --boot "exec /t/sotl-hil serve --device socketcan:vcan0 \$SOTL_HIL_NODE_ARGS" \
  --junit "$OUT/vcan.xml" --verdicts "$OUT/vcan.tsv" /t/scenarios/*.toml >"$OUT/run.log" 2>&1 || rc=$?
tail -3 "$OUT/run.log"
exit $rc' || { echo "hil-vcan: the run in the VM failed" >&2; cat "$RESULTS"/inline-1/run.log >&2 2>/dev/null || true; exit 1; }

cp "$RESULTS/inline-1/vcan.xml" "$RESULTS/inline-1/vcan.tsv" "$OUT/"
cp "$RESULTS/inline-1/run.log" "$OUT/vcan-run.log"
cargo build --quiet -p sotl-hil
"$TARGET/debug/sotl-hil" run --device inproc --verdicts "$OUT/vcan-inproc.tsv" "${scenarios[@]}" >/dev/null
if cmp -s "$OUT/vcan.tsv" "$OUT/vcan-inproc.tsv"; then
  echo "hil-vcan: 1 passed, 0 failed (SocketCAN on vcan0: verdicts identical to the in-process run, $(( $(date +%s) - t0 )) s)"
else
  diff "$OUT/vcan-inproc.tsv" "$OUT/vcan.tsv" >&2 || true
  echo "hil-vcan: 0 passed, 1 failed (verdicts differ)" >&2
  exit 1
fi
