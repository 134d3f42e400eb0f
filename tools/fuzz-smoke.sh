#!/usr/bin/env bash
# Fuzz smoke run: every cargo-fuzz target of the fuzz packages (protocol/fuzz: the decoder, the
# E2E receiver, the SLCAN decoder; firmware/node/fuzz: the node fed frame sequences) for SECONDS
# seconds each (default 30), starting from the committed seed corpus. Exits non-zero when a target
# crashes (the input is left in <package>/artifacts/<target>/).
#
#   tools/fuzz-smoke.sh 30
#
# Needs the nightly toolchain (cargo +nightly) and cargo-fuzz; installs cargo-fuzz with cargo install
# when it is missing. New inputs found go to a scratch corpus under the fuzz target dir, so the
# committed seeds stay as they are.
set -euo pipefail

secs="${1:-30}"
case "$secs" in '' | *[!0-9]*) echo "usage: $0 SECONDS" >&2; exit 2 ;; esac
root="$(cd "$(dirname "$0")/.." && pwd)"

if ! cargo +nightly --version >/dev/null 2>&1; then
    echo "fuzz-smoke.sh: FAIL: no nightly toolchain (cargo +nightly); cargo-fuzz needs it" >&2
    exit 1
fi
# cargo-fuzz is pinned: the version CI was last run with.
CARGO_FUZZ_VERSION=0.13.2
if ! cargo +nightly fuzz --version 2>/dev/null | grep -q " $CARGO_FUZZ_VERSION"; then
    echo "fuzz-smoke.sh: installing cargo-fuzz $CARGO_FUZZ_VERSION (cargo install)" >&2
    cargo +nightly install cargo-fuzz --version "$CARGO_FUZZ_VERSION" --locked
fi

status=0
for package in protocol/fuzz firmware/node/fuzz; do
    here="$root/$package"
    cd "$here"
    target_dir="${CARGO_TARGET_DIR:-$here/target}"
    scratch="$target_dir/fuzz-scratch"
    for t in $(cargo +nightly fuzz list); do
        mkdir -p "$scratch/$t" "$here/artifacts/$t"
        echo "== fuzz $t ($package) for ${secs}s" >&2
        start=$(date +%s)
        if cargo +nightly fuzz run --target-dir "$target_dir" "$t" "$scratch/$t" "$here/corpus/$t" -- \
            -max_total_time="$secs" -rss_limit_mb=2048 -print_final_stats=1 2>"$scratch/$t.log"; then
            runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$scratch/$t.log" | grep -o '[0-9]*$' || echo '?')
            echo "== fuzz $t: ok, $runs runs in $(( $(date +%s) - start ))s (build included)" >&2
        else
            status=1
            echo "== fuzz $t: FAILED (log: $scratch/$t.log)" >&2
            tail -n 40 "$scratch/$t.log" >&2
        fi
    done
done
exit "$status"
