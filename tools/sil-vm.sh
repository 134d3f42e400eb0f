#!/usr/bin/env bash
# Software in the loop on real SocketCAN. This machine's kernel has no
# CAN, so the runs happen in the vcan VM (tools/vcan-vm.sh: Debian kernel under TCG, busybox,
# can-utils); the binaries are static musl builds of sotl-sim and sotl-node.
#
# In the VM (tools/vm/sil-check.sh):
#   1. for each run below: the direct run, then the same run over vcan0 with 100 separate
#      sotl-node processes (one per intersection, started by the simulator), captured by
#      can-utils' candump -L; summary and per-tick series must be byte-identical;
#   2. interop: cansend injects a master's sync and detector frames for node 1 (made by
#      `sotl-node frames`), a sotl-node answers each tick with a lamp state, candump captures
#      it all and the project's DBC decoder must decode it cleanly;
#   3. throughput of the three paths in one run (`sotl-sim bench-bus --socketcan vcan0`).
# Then on the host:
#   4. the VM's results must be the host's direct results, byte for byte;
#   5. every captured log is decoded by the project's DBC decoder (`sotl-sim candump-decode
#      --strict`, which also holds it against sotl-protocol's decoder) and by python cantools
#      with protocol/sotl.dbc (protocol/tools/check_dbc.py): cantools must agree with the
#      project's decoder on every frame.
#
#   tools/sil-vm.sh            exit 0 iff everything passed
#
# TCG is slow: the runs are short (SIL_TICKS ticks, default 300) and the paper's grid (100
# intersections). Env: SIL_TICKS, SIL_BENCH_TICKS (default 2000), SIL_BENCH_REPEATS (default 3),
# CARGO_TARGET_DIR, VM_WORK (default work/vm-sil), VM_TIMEOUT (default 900), VM_MEM (default 1G),
# VM_SMP (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
# its own VM cache and scratch (tools/test-vcan.sh uses work/vm; both may run at once)
VM_WORK=${VM_WORK:-$ROOT/work/vm-sil}
export VM_WORK
export VM_TIMEOUT=${VM_TIMEOUT:-900} VM_MEM=${VM_MEM:-1G} VM_SMP=${VM_SMP:-2}
TICKS=${SIL_TICKS:-300}
BENCH_TICKS=${SIL_BENCH_TICKS:-2000}
BENCH_REPEATS=${SIL_BENCH_REPEATS:-3}
t0=$(date +%s)
fail() { echo "sil-vm: FAIL: $*" >&2; exit 1; }

cargo build --release --locked -q -p sotl-sim -p sotl-node --target x86_64-unknown-linux-musl
BIN=$TARGET_DIR/x86_64-unknown-linux-musl/release
SIM=$BIN/sotl-sim
NODE=$BIN/sotl-node
echo "sil-vm: built sotl-sim and sotl-node (static musl) in $(( $(date +%s) - t0 ))s"

W=$VM_WORK/sil
rm -rf "$W"; mkdir -p "$W"
cat >"$W/sil.conf" <<EOF
platoon-a-counts --experiment a --method sotl-platoon --cars 800 --ticks $TICKS --seed 1
nocorr-b-loops --experiment b --method no-corr --cars 600 --detectors loop --faulty 0.2 --reset-every 100 --ticks $TICKS --seed 2
EOF
printf 'TICKS=%s\nBENCH_TICKS=%s\nBENCH_REPEATS=%s\n' "$TICKS" "$BENCH_TICKS" "$BENCH_REPEATS" >"$W/sil.env"

# the host's own direct runs, with the same static binary
while read -r name args; do
  "$SIM" run $args --series "$W/$name.host.csv" >"$W/$name.host.txt"
done <"$W/sil.conf"

OUT=$VM_WORK/sil-results
t1=$(date +%s)
tools/vcan-vm.sh -b "$SIM" -b "$NODE" -f "$W/sil.conf:/t/sil.conf" -f "$W/sil.env:/t/sil.env" \
  -s tools/vm/sil-check.sh -o "$OUT" || fail "the VM checks failed (console above)"
echo "sil-vm: VM done in $(( $(date +%s) - t1 ))s"
R=$OUT/sil-check

PY=$(bash tools/python-env.sh)  # pinned cantools in the project's .venv
while read -r name args; do
  # 4. the VM's direct run and its run over vcan0 are the host's direct run
  for k in direct bus; do
    cmp <(grep -v '^wall_s' "$W/$name.host.txt") <(grep -v '^wall_s' "$R/$name.$k.txt") \
      || fail "$name: the VM's $k summary differs from the host's direct run"
    cmp "$W/$name.host.csv" "$R/$name.$k.csv" || fail "$name: the VM's $k series differs from the host's"
  done
  # 5. candump's capture and the master's own log: our DBC decoder, then cantools against it
  for log in candump master; do
    f=$R/$name.$log.log
    "$SIM" candump-decode --strict --quiet "$f" --expect-out "$W/$name.$log.expect" \
      || fail "$name: $log log does not decode cleanly"
    "$PY" protocol/tools/check_dbc.py --quiet "$f" --expect "$W/$name.$log.expect" \
      || fail "$name: cantools disagrees with the project's decoder on the $log log"
  done
  # 6. stock tools alone: `python -m cantools decode` with the shipped DBC decodes every frame
  bash protocol/tools/cantools_decode_all.sh "$R/$name.candump.log" || fail "$name: cantools decode left frames unknown"
  echo "sil-vm: $name: host, VM direct and VM over vcan0 byte-identical; $(wc -l <"$R/$name.candump.log") captured frames decoded alike by cantools and the project"
done <"$W/sil.conf"
"$SIM" candump-decode --strict --quiet "$R/interop.log" --expect-out "$W/interop.expect" || fail "interop log"
"$PY" protocol/tools/check_dbc.py --quiet "$R/interop.log" --expect "$W/interop.expect" || fail "interop: cantools disagrees"
echo "sil-vm: throughput in the VM (TCG, $VM_SMP vCPUs):"
sed 's/^/  /' "$R/bench.txt"
echo "sil-vm: PASS ($(( $(date +%s) - t0 ))s)"
