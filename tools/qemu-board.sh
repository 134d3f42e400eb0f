#!/usr/bin/env bash
# Builds the emulated board (firmware/boards/mps2-an386) and boots it under QEMU, always under
# `timeout` (a hung firmware fails instead of hanging CI).
#
#   tools/qemu-board.sh selftest    the controller through every scripted detector timeline on the
#                                   target (exit 0), plus the harness checks: a deliberately wrong
#                                   expectation must exit 1, a deliberate panic must exit 3
#   tools/qemu-board.sh step-cost   instructions per control step, under -icount shift=0
#   tools/qemu-board.sh site-selftest  the compiled-in site's node (four-phase by default) through
#                                   random detector pages, every lamp state judged (exit 0)
#   tools/qemu-board.sh site-step-cost instructions per site node tick, under -icount shift=0
#   tools/qemu-board.sh site-digest digests of the site node's lamps and SLCAN bytes on the
#                                   site-step-cost ticks, per method (same digests: same output)
#   tools/qemu-board.sh smoke       boots `node` with UART0 on a unix socket and runs the host
#                                   smoke client (hil/board-smoke) against it
#   tools/qemu-board.sh node [ARG...]  boots `node` on SOTL_SLCAN_SOCK (default /tmp/sotl-node.sock)
#                                   and waits for a client (ARGs: see the board README)
#   tools/qemu-board.sh all         selftest, step-cost, site-selftest, site-step-cost,
#                                   site-digest, smoke (what CI runs)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BOARD=$ROOT/firmware/boards/mps2-an386
ELF_DIR=$BOARD/target/thumbv7em-none-eabihf/release
RUN=$ROOT/tools/qemu-run.sh

bash "$ROOT/tools/board-deps.sh" qemu defmt-print

build() {
  (cd "$BOARD" && cargo build --release --locked --quiet)
}

expect_exit() { # expect_exit CODE WHAT COMMAND...
  local want=$1 what=$2; shift 2
  local rc=0
  "$@" || rc=$?
  if [ "$rc" != "$want" ]; then
    echo "qemu-board: $what: exit $rc, expected $want" >&2
    return 1
  fi
  echo "qemu-board: $what: exit $rc as expected"
}

selftest() {
  expect_exit 0 "selftest" env SOTL_QEMU_TIMEOUT=30 "$RUN" "$ELF_DIR/selftest"
  expect_exit 1 "selftest wrong-expectation (must fail)" \
    env SOTL_QEMU_TIMEOUT=30 "$RUN" "$ELF_DIR/selftest" wrong-expectation
  expect_exit 3 "selftest panic (HardFault handler exit)" env SOTL_QEMU_TIMEOUT=30 "$RUN" "$ELF_DIR/selftest" panic
}

site_selftest() {
  expect_exit 0 "site_selftest" env SOTL_QEMU_TIMEOUT=120 "$RUN" "$ELF_DIR/site_selftest"
}

site_step_cost() {
  expect_exit 0 "site_step_cost" env SOTL_QEMU_TIMEOUT=120 SOTL_QEMU_ICOUNT=shift=0 "$RUN" "$ELF_DIR/site_step_cost"
}

site_digest() {
  expect_exit 0 "site_digest" env SOTL_QEMU_TIMEOUT=120 "$RUN" "$ELF_DIR/site_digest"
}

step_cost() {
  expect_exit 0 "step_cost" env SOTL_QEMU_TIMEOUT=60 SOTL_QEMU_ICOUNT=shift=0 "$RUN" "$ELF_DIR/step_cost"
}

smoke() {
  local dir sock node=7 qpid rc=0 qrc=0
  dir=$(mktemp -d)
  sock=$dir/slcan.sock
  (cd "$ROOT/hil/board-smoke" && cargo build --release --locked --quiet)
  SOTL_QEMU_TIMEOUT=60 SOTL_SLCAN_SOCK=$sock "$RUN" "$ELF_DIR/node" node=$node method=sotl-request \
    >"$dir/node.log" 2>&1 &
  qpid=$!
  timeout 60 "$ROOT/hil/board-smoke/target/release/sotl-board-smoke" "$sock" "$node" || rc=$?
  wait "$qpid" || qrc=$?
  sed 's/^/  node: /' "$dir/node.log"
  rm -rf "$dir"
  [ "$rc" = 0 ] || { echo "qemu-board: smoke client failed ($rc)" >&2; return 1; }
  [ "$qrc" = 0 ] || { echo "qemu-board: node exited $qrc (expected 0 after the end sync)" >&2; return 1; }
  echo "qemu-board: smoke: pass"
}

cmd=${1:-all}
shift || true
t0=$(date +%s)
build
case $cmd in
  selftest) selftest ;;
  step-cost) step_cost ;;
  site-selftest) site_selftest ;;
  site-step-cost) site_step_cost ;;
  site-digest) site_digest ;;
  smoke) smoke ;;
  node) SOTL_QEMU_TIMEOUT=${SOTL_QEMU_TIMEOUT:-600} SOTL_SLCAN_SOCK=${SOTL_SLCAN_SOCK:-/tmp/sotl-node.sock} \
          exec "$RUN" "$ELF_DIR/node" "$@" ;;
  all) selftest; step_cost; site_selftest; site_step_cost; site_digest; smoke ;;
  *) echo "usage: tools/qemu-board.sh selftest|step-cost|site-selftest|site-step-cost|site-digest|smoke|node [ARG...]|all" >&2; exit 2 ;;
esac
echo "qemu-board: $cmd done in $(( $(date +%s) - t0 )) s"
