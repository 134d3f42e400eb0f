#!/usr/bin/env bash
# Prints the release .text size of the no_std crates built for thumbv7em-none-eabihf.
#
# The workspace's release profile uses thin LTO, which leaves LLVM bitcode in rlibs; this build
# turns LTO off and uses one codegen unit so the rlib holds real Cortex-M4F object code to measure.
set -euo pipefail
cd "$(dirname "$0")/.."
SIZE="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin/llvm-size"
[ -x "$SIZE" ] || { echo "llvm-size missing: rust-toolchain.toml lists the llvm-tools component" >&2; exit 3; }
for crate in sotl-firmware "$@"; do
  CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 \
    cargo build -q --release --locked -p "$crate" --target thumbv7em-none-eabihf --target-dir target/size
  rlib="target/size/thumbv7em-none-eabihf/release/lib${crate//-/_}.rlib"
  "$SIZE" -A "$rlib" | awk -v c="$crate" '
    /^\.text/ {t += $2} /^\.rodata/ {r += $2} /^\.data/ {d += $2} /^\.bss/ {b += $2}
    END {printf "%s (thumbv7em-none-eabihf, release): .text %d B, .rodata %d B, .data %d B, .bss %d B\n", c, t, r, d, b}'
done
