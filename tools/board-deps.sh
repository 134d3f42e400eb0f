#!/usr/bin/env bash
# Installs what the board builds and the emulated board need, when missing; quiet when present.
#
#   tools/board-deps.sh [WHAT...]     WHAT: qemu defmt-print llvm-tools flip-link (default: all)
#
#   qemu         qemu-system-arm, through tools/install-deps.sh (Debian, bookworm-backports)
#   defmt-print  decodes defmt logs on the host: cargo install, about 70 s on 2 cores
#   llvm-tools   the rustup component whose llvm-size tools/board-size.sh uses (seconds)
#   flip-link    the stack-overflow-protecting linker of the STM32F405 board: cargo install, about 5 s
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
DEFMT_PRINT_VERSION=1.2.0
FLIP_LINK_VERSION=0.1.12

want=("$@")
((${#want[@]})) || want=(qemu defmt-print llvm-tools flip-link)

cargo_install() { # cargo_install CRATE VERSION
  local t0; t0=$(date +%s)
  echo "board-deps: cargo install $1 $2 (once)" >&2
  cargo install --locked --quiet "$1" --version "$2" >&2
  echo "board-deps: $1 installed in $(( $(date +%s) - t0 )) s" >&2
}

for w in "${want[@]}"; do
  case $w in
    qemu) command -v qemu-system-arm >/dev/null || bash "$ROOT/tools/install-deps.sh" ;;
    defmt-print) command -v defmt-print >/dev/null || cargo_install defmt-print "$DEFMT_PRINT_VERSION" ;;
    flip-link) command -v flip-link >/dev/null || cargo_install flip-link "$FLIP_LINK_VERSION" ;;
    llvm-tools)
      sysroot=$(cd "$ROOT" && rustc --print sysroot)
      [ -x "$sysroot/lib/rustlib/x86_64-unknown-linux-gnu/bin/llvm-size" ] \
        || (cd "$ROOT" && rustup component add llvm-tools >&2) ;;
    *) echo "board-deps: unknown: $w" >&2; exit 2 ;;
  esac
done
