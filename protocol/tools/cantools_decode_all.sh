#!/usr/bin/env bash
# Stock-tool check: `python -m cantools decode` with the shipped protocol/sotl.dbc, and no project
# code, must decode every frame of each candump -L log given (no "Unknown frame id", one decoded
# line per frame).
#
#   protocol/tools/cantools_decode_all.sh LOG...
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
PY=$(bash "$root/tools/python-env.sh")
status=0
for log in "$@"; do
  frames=$(grep -c '#' "$log" || true)
  decoded=$("$PY" -m cantools decode --single-line "$root/protocol/sotl.dbc" <"$log")
  unknown=$(grep -c 'Unknown frame id' <<<"$decoded" || true)
  named=$(grep -cE ' :: [A-Za-z]+(_[0-9]+)?\(' <<<"$decoded" || true)
  echo "cantools decode: $log: $frames frames, $named decoded by name, $unknown unknown" >&2
  if [ "$frames" = 0 ] || [ "$unknown" != 0 ] || [ "$named" != "$frames" ]; then
    grep -m3 -vE ' :: [A-Za-z]+(_[0-9]+)?\(' <<<"$decoded" >&2 || true
    status=1
  fi
done
exit $status
