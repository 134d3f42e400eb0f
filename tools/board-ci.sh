#!/usr/bin/env bash
# Everything CI runs for the board packages (firmware/boards/*), the node they share
# (firmware/node) and the emulated board's host-side smoke tool (hil/board-smoke), each step timed:
#
#   tools/board-ci.sh
#
#  1. tools needed: qemu-system-arm, defmt-print, flip-link, llvm-tools (tools/board-deps.sh)
#  2. rustfmt --check and clippy -D warnings of every board package
#  3. host tests of the shared node logic (firmware/node)
#  4. both boards build for thumbv7em-none-eabihf; flash/RAM report and the STM32 budget check
#  5. the emulated board under QEMU: selftest (+ its 2 negative checks), step cost, smoke test
# The board packages and the smoke tool are excluded from the host workspace, so the workspace's
# cargo commands do not see them; each is built in its own folder with its own Cargo.lock and
# target/.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=$ROOT/firmware/boards
NODE=$ROOT/firmware/node
SMOKE=$ROOT/hil/board-smoke
t_all=$(date +%s)

step() { # step NAME COMMAND...
  local name=$1 t0; shift
  t0=$(date +%s)
  printf '\n--- boards: %s\n' "$name"
  "$@"
  printf -- '--- boards: %s: ok (%ss)\n' "$name" "$(( $(date +%s) - t0 ))"
}

in_dir() { (cd "$1" && shift && "$@"); }

lint() {
  for dir in "$NODE" "$SMOKE" "$B/stm32f405" "$B/mps2-an386"; do
    in_dir "$dir" cargo fmt --check
  done
  in_dir "$NODE" cargo clippy --locked --all-targets -q -- -D warnings
  in_dir "$SMOKE" cargo clippy --locked --all-targets -q -- -D warnings
  in_dir "$B/stm32f405" cargo clippy --locked --release -q -- -D warnings
  in_dir "$B/stm32f405" cargo clippy --locked --release -q --features lamp-readback \
    --target-dir target/lamp-readback -- -D warnings
  in_dir "$B/mps2-an386" cargo clippy --locked --release -q -- -D warnings
}

step "tools (qemu, defmt-print, flip-link, llvm-tools)" bash "$ROOT/tools/board-deps.sh"
step "fmt + clippy -D warnings" lint
step "host tests of the node logic" in_dir "$NODE" cargo test --locked -q
step "thumbv7em builds, flash and RAM" bash "$ROOT/tools/board-size.sh"
step "emulated board under QEMU" bash "$ROOT/tools/qemu-board.sh" all
printf '\nboards: all checks passed in %ss\n' "$(( $(date +%s) - t_all ))"
