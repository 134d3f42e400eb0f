#!/usr/bin/env bash
# The HIL scenario suite (hil/scenarios/*.toml) against the in-process native node and against the
# emulated board (firmware/boards/mps2-an386 `node`, booted fresh under QEMU for every scenario,
# SLCAN over its UART0 socket). Passes only when both runs pass (the must-fail scenario failing as
# intended) AND their verdict lists are identical; it also compares the two runs' recordings
# (every frame, every tick) and fails when a scenario without a bus silence differs (a silence is
# timed by the wall clock on the board, by virtual time in-process, so only its verdicts compare).
#
#   tools/hil-suite.sh [SCENARIO...]     default: every hil/scenarios/*.toml, then the site
#                                        scenarios (tools/site-hil.sh: hil/site-scenarios/*.toml
#                                        natively, every site with scenarios on the emulated board)
#
# Both runs record the node's hi-resolution event log (`--event-log`: the in-process node's log
# switched on, the board booted with `event-log=MS`, each sending its events as EventRecord
# frames) and the two devices' ATSPM CSV files must be byte-identical, scenario by scenario.
#
# Writes into ${SOTL_HIL_OUT:-target/hil}: inproc.xml, qemu.xml (JUnit), inproc.tsv, qemu.tsv
# (verdict lists), inproc/ and qemu/ (each scenario's recording; the board's defmt log, events
# included, as NAME.boot.log), inproc-events/ and qemu-events/ (NAME.csv, NAME.detectors.csv,
# NAME.annotations.csv). Every QEMU boot runs under `timeout` (tools/qemu-run.sh), and each harness run
# under `timeout` too.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
t0=$(date +%s%N)

OUT=${SOTL_HIL_OUT:-$ROOT/target/hil}
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
ELF=$ROOT/firmware/boards/mps2-an386/target/thumbv7em-none-eabihf/release/node
HIL=$TARGET/debug/sotl-hil

sites=0
if (($#)); then scenarios=("$@"); else scenarios=("$ROOT"/hil/scenarios/*.toml); sites=1; fi

bash "$ROOT/tools/board-deps.sh" qemu defmt-print
echo "hil-suite: building sotl-hil and the emulated board"
cargo build --quiet -p sotl-hil
# The board package keeps its own target/ (its .cargo/config.toml, memory.x): never the host's
# CARGO_TARGET_DIR, or the ELF lands elsewhere and a stale one could be booted.
(cd "$ROOT/firmware/boards/mps2-an386" && env -u CARGO_TARGET_DIR cargo build --release --locked --quiet --bin node)
[ -f "$ELF" ] || { echo "hil-suite: the board build left no $ELF" >&2; exit 1; }

rm -rf "$OUT"
mkdir -p "$OUT"
sock_dir=$(mktemp -d)
trap 'rm -rf "$sock_dir"' EXIT

rc_in=0
echo "hil-suite: === in-process native node ==="
timeout 300 "$HIL" run --device inproc --junit "$OUT/inproc.xml" --verdicts "$OUT/inproc.tsv" \
  --log "$OUT/inproc" --event-log "$OUT/inproc-events" "${scenarios[@]}" || rc_in=$?

rc_q=0
echo "hil-suite: === emulated board (mps2-an386 under QEMU, SLCAN on UART0) ==="
# The boot command runs under `sh -c` for every scenario, with the scenario's node arguments in
# SOTL_HIL_NODE_ARGS and the socket in SOTL_SLCAN_SOCK (which tools/qemu-run.sh serves UART0 on).
export SOTL_HIL_ELF=$ELF SOTL_HIL_RUNNER=$ROOT/tools/qemu-run.sh
timeout 600 "$HIL" run --device "slcan:$sock_dir/slcan.sock" \
  --boot 'SOTL_QEMU_TIMEOUT=120 exec "$SOTL_HIL_RUNNER" "$SOTL_HIL_ELF" $SOTL_HIL_NODE_ARGS' \
  --junit "$OUT/qemu.xml" --verdicts "$OUT/qemu.tsv" --log "$OUT/qemu" --event-log "$OUT/qemu-events" \
  "${scenarios[@]}" \
  || rc_q=$?

fail=0
[ "$rc_in" = 0 ] || { echo "hil-suite: in-process run failed (exit $rc_in)" >&2; fail=1; }
[ "$rc_q" = 0 ] || { echo "hil-suite: emulated-board run failed (exit $rc_q)" >&2; fail=1; }
if cmp -s "$OUT/inproc.tsv" "$OUT/qemu.tsv"; then
  echo "hil-suite: verdict lists identical ($(grep -vc '^#' "$OUT/inproc.tsv") verdicts)"
else
  echo "hil-suite: verdict lists DIFFER:" >&2
  diff "$OUT/inproc.tsv" "$OUT/qemu.tsv" >&2 || true
  fail=1
fi
if command -v python3 >/dev/null; then
  python3 -c 'import sys, xml.etree.ElementTree as E
for f in sys.argv[1:]:
    r = E.parse(f).getroot()
    print("hil-suite: %s: well-formed JUnit, %s cases, %s failures, %s errors" % (f.rsplit("/", 1)[-1], r.get("tests"), r.get("failures"), r.get("errors")))' \
    "$OUT/inproc.xml" "$OUT/qemu.xml" || { echo "hil-suite: JUnit XML not well-formed" >&2; fail=1; }
fi
# compare WHAT NATIVE_DIR BOARD_DIR GLOB: every file of the native run must be byte-identical to
# the board's, except a scenario with a bus silence (its recording shows "(no lamp state)"),
# whose local-mode ticks follow the board's wall clock and virtual time in-process.
compare() {
  local what=$1 native=$2 board=$3 glob=$4 f name same=0 all=0
  for f in "$native"/$glob; do
    [ -e "$f" ] || continue
    name=$(basename "$f")
    all=$((all + 1))
    if cmp -s "$f" "$board/$name"; then
      same=$((same + 1))
    elif grep -q '(no lamp state)' "$OUT/inproc/${name%%.*}.log" 2>/dev/null; then
      echo "hil-suite: $name: $what differ across a bus silence (timing); verdicts compared"
    else
      echo "hil-suite: $name: $what DIFFER between the native node and the board" >&2
      diff "$f" "$board/$name" | head -20 >&2 || true
      fail=1
    fi
  done
  echo "hil-suite: $same of $all $what byte-identical on both devices"
}
compare recordings "$OUT/inproc" "$OUT/qemu" '*.log'
compare "event-log files" "$OUT/inproc-events" "$OUT/qemu-events" '*.csv'
rows=$(cat "$OUT"/inproc-events/*.csv 2>/dev/null | grep -vc '^TimeStamp\|^DeviceId' || true)
echo "hil-suite: $rows event rows in the native node's logs"
[ "$rows" -gt 0 ] || { echo "hil-suite: the event logs hold no event" >&2; fail=1; }
if [ "$sites" = 1 ]; then
  echo "hil-suite: === site scenarios (tools/site-hil.sh) ==="
  SOTL_HIL_OUT=$OUT/site bash "$ROOT/tools/site-hil.sh" || { echo "hil-suite: site scenarios failed" >&2; fail=1; }
fi
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
echo "hil-suite: JUnit and verdicts in $OUT; took $((ms / 1000)).$(printf '%03d' $((ms % 1000))) s"
if [ "$fail" = 0 ]; then
  echo "hil-suite: PASS (both devices pass, identical verdicts)"
else
  echo "hil-suite: FAIL" >&2
fi
exit "$fail"
