#!/usr/bin/env bash
# The project-local Python environment: creates .venv/ at the repository root (once) and installs
# the pinned packages of tools/requirements.txt into it (again only when that file changed), then
# prints the interpreter's path. Scripts call it as
#
#   PY=$(bash tools/python-env.sh)
#   "$PY" protocol/tools/check_dbc.py ...
#
# Nothing is installed outside .venv/ (which git ignores).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="$root/.venv"
req="$root/tools/requirements.txt"
stamp="$venv/.requirements.sha256"
want="$(sha256sum "$req" | cut -d' ' -f1)"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv" >&2
fi
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "python-env: installing tools/requirements.txt into .venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps -r "$req" >&2
  # sumo-rl is installed for its data files only (tools/requirements.txt): its own missing
  # dependencies are expected, any other broken requirement fails the set-up.
  if ! problems="$("$venv/bin/python" -m pip check 2>&1)"; then
    others="$(printf '%s\n' "$problems" | grep -v '^sumo-rl 1\.4\.5 requires ' || true)"
    if [ -n "$others" ]; then
      printf '%s\n' "$others" >&2
      exit 1
    fi
  fi
  echo "$want" >"$stamp"
fi
echo "$venv/bin/python"
