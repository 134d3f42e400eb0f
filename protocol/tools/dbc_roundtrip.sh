#!/usr/bin/env bash
# The encoder and python cantools (with sotl.dbc) must agree on every frame of a generated log:
# 100 ticks x 100 intersections, about 34 000 frames; every E2E CRC is also checked in Python.
#
#   protocol/tools/dbc_roundtrip.sh
#
# cantools comes from the project's pinned Python environment (tools/python-env.sh).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
PY=$(bash "$root/tools/python-env.sh")
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$root"
cargo run -q -p sotl-protocol --example candump_log -- \
    --ticks 100 --nodes 100 --seed 1 --out "$tmp/sotl.log" --expect "$tmp/sotl.expect"
"$PY" "$here/check_dbc.py" "$tmp/sotl.log" --expect "$tmp/sotl.expect" --quiet
# And a corrupted frame must be caught.
"$PY" - "$tmp/sotl.log" "$tmp/bad.log" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines(keepends=True)
head, data = lines[1].rstrip("\n").split("#")
lines[1] = "%s#%02X%s\n" % (head, int(data[:2], 16) ^ 0x01, data[2:])  # flip one bit of a DetectorCounts CRC
open(sys.argv[2], "w").writelines(lines)
PY
if "$PY" "$here/check_dbc.py" "$tmp/bad.log" --quiet 2>/dev/null; then
    echo "dbc_roundtrip: FAIL: a corrupted frame was not detected" >&2
    exit 1
fi
echo "dbc_roundtrip: ok" >&2
