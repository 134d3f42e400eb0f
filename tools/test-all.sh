#!/usr/bin/env bash
# The whole test suite: the README's test command; .ci/run calls exactly this.
#
#   tools/test-all.sh
#
# On a fresh machine it first installs what the tests need: the Rust targets and components that
# rust-toolchain.toml lists (through rustup), and the Debian packages (tools/install-deps.sh:
# installs them as root, else names them and stops). Every tier prints its wall time; a tier that
# cannot run says why, loudly, and fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
t_all=$(date +%s)

tier() { # tier NAME COMMAND...
  local name=$1; shift
  local t0; t0=$(date +%s)
  printf '\n=== %s\n' "$name"
  "$@"
  printf '=== %s: ok (%ss)\n' "$name" "$(( $(date +%s) - t0 ))"
}

setup() {
  # rustup installs the pinned toolchain with its targets and components on first use.
  command -v rustup >/dev/null || { echo "rustup is required (the toolchain is pinned in rust-toolchain.toml)" >&2; exit 3; }
  rustup toolchain install >/dev/null
  rustup target list --installed
  bash tools/install-deps.sh
  # the pinned Python packages (tools/requirements.txt) in the project's own .venv
  bash tools/python-env.sh
}

host_checks() {
  cargo fmt --all --check
  cargo clippy --workspace --all-targets --locked -- -D warnings
  # the in-VM test binary sits behind a private feature the workspace run never builds
  cargo clippy -p sotl-bus --all-targets --features _vcan-check --locked -- -D warnings
  RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked -q
}

host_tests() {
  local log=target/test-all-host-tests.log
  mkdir -p target
  if ! cargo test --workspace --locked >"$log" 2>&1; then
    grep -E '^(test |---- |failures:|error)|panicked' "$log" | tail -60
    echo "host tests FAILED; full log: $log" >&2
    return 1
  fi
  grep -E '^test result' "$log" | awk '{p += $4; f += $6; i += $8} END {printf "host tests: %d passed, %d failed, %d ignored\n", p, f, i}'
}

watch_tmux() {
  # `sotl-sim watch` in a detached 80x24 tmux session: keys sent, the pane read back, the
  # terminal restored on quit and on Ctrl-C, a too-small terminal refused (about 5 s)
  bash tools/watch-tmux-test.sh
}

long_properties() {
  # 20 million random control steps with random loop, card and lamp-driver faults (release build)
  SOTL_LONG_STEPS=20000000 cargo test --release --locked -q -p sotl-firmware --test long_random_faults -- --nocapture 2>&1 \
    | grep -E 'long random faults|test result|panicked|FAILED'
  test "${PIPESTATUS[0]}" = 0 || return 1
  # 10 million node steps driven by random frame scripts (resets, flash, banks, late and early
  # syncs, clock steps), the lamp-sequence rules checked on every lamp state handed out
  SOTL_LONG_STEPS=10000000 cargo test --release --locked -q -p sotl-firmware-node --test long_random_frames -- --nocapture 2>&1 \
    | grep -E 'long random frames|test result|panicked|FAILED'
  test "${PIPESTATUS[0]}" = 0
}

thumb_builds() {
  cargo build --release --locked -p sotl-firmware -p sotl-protocol --target thumbv7em-none-eabihf
  cargo build --release --locked -p sotl-protocol --features defmt --target thumbv7em-none-eabihf
  bash tools/firmware-size.sh sotl-protocol
}

dbc_interop() {
  # the encoder and python cantools (reading protocol/sotl.dbc) agree on ~34 000 frames
  bash protocol/tools/dbc_roundtrip.sh
  # every frame of a four-phase site run over the virtual bus (syncs, site detector and lamp
  # pages, status) decodes with stock cantools
  local log
  log="$(mktemp --suffix=.log)"
  cargo run --release --locked -q -p sotl-sim -- run --site firmware/sites/four-phase.toml \
    --method sotl-phase --ticks 3000 --bus virtual --candump "$log" >/dev/null
  bash protocol/tools/cantools_decode_all.sh "$log"
  rm -f "$log"
}

atspm_logs() {
  # PyPI's atspm aggregates the event logs of the paper's grid and a shipped site; its arrivals
  # on green, split failures, terminations and actuations agree with the project's own figures
  bash tools/atspm-ci.sh
}

sumo_cosim() {
  # the one-way 3x3 grid driven by the project's controllers through TraCI against real SUMO,
  # and the libsumo backend (SUMO in the same process) against it
  bash tools/sumo-ci.sh
  # the libsumo backend's code, which the workspace's clippy (built without SUMO) does not see
  cargo clippy -q -p sotl-sumo --all-targets --features libsumo --locked -- -D warnings
}

boards() {
  # both board packages for thumbv7em-none-eabihf with flash/RAM budgets, and the emulated board
  # under QEMU: on-target selftest, instructions per control step, SLCAN smoke test
  bash tools/board-ci.sh
}

hil_suite() {
  # the scenario suite against the native node in-process and the emulated board under QEMU:
  # both pass (the must-fail scenario failing as marked) with identical verdict lists
  bash tools/hil-suite.sh
}

vcan_vm() {
  # real SocketCAN: Debian's kernel in a QEMU VM (TCG), vcan0, static musl test binaries,
  # can-utils interop, the captured log decoded by python cantools on the host
  bash tools/test-vcan.sh
  # the HIL suite again, over real SocketCAN: a native node on vcan0 inside the VM
  bash tools/hil-vcan.sh
  # SIL: the simulator with 100 sotl-node processes over vcan0, byte-identical to the direct run;
  # can-utils candump/cansend interop; the captured logs decoded by the DBC and by cantools alike
  bash tools/sil-vm.sh
}

fuzz_smoke() {
  # every cargo-fuzz target for a fixed time, from the committed seed corpus (nightly toolchain)
  bash tools/fuzz-smoke.sh "${SOTL_FUZZ_SECONDS:-15}"
}

tier "setup (toolchain targets, Debian packages)" setup
tier "fmt, clippy -D warnings, rustdoc -D warnings" host_checks
tier "host tests (workspace)" host_tests
tier "sotl-sim watch in tmux (short)" watch_tmux
tier "long property tests with random faults" long_properties
tier "thumbv7em-none-eabihf builds and sizes" thumb_builds
tier "DBC interop with python cantools" dbc_interop
tier "ATSPM reads the event logs (atspm 2.6.1)" atspm_logs
tier "SUMO co-simulation (short)" sumo_cosim
tier "boards: builds, sizes, emulated board under QEMU" boards
tier "HIL suite: native node and emulated board" hil_suite
tier "SocketCAN on vcan0 in a VM" vcan_vm
tier "fuzz smoke runs" fuzz_smoke

printf '\nALL TIERS PASSED in %ss\n' "$(( $(date +%s) - t_all ))"
