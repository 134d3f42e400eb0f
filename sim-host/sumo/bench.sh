#!/usr/bin/env bash
# Benchmark (run by hand, not a test): simulation steps per second on the one-way 10x10 grid
# (3600 one-second steps, 300 vehicles an hour per street, seed 1) with every light driven by
# the project's sotl-platoon over TraCI, against SUMO running its own static and actuated
# programs (through the same TraCI stepping, a simulated minute per exchange), and SUMO alone
# without TraCI.
#
#   sim-host/sumo/bench.sh [OUT]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
PY=$(bash tools/python-env.sh)
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
cargo build -q --release --locked -p sotl-sumo
bin="$root/target/release/sotl-sumo"
"$bin" --python "$PY" grid --size 10 --veh-per-hour 300 --end 3600 --out "$out" >/dev/null
net="$out/grid10.net.xml"; routes="$out/grid10.rou.xml"
printf '| controller | steps/s |\n|---|---|\n'
for m in sotl-platoon sumo:static sumo:actuated; do
    dir="$out/bench-${m/:/-}"
    "$bin" --python "$PY" run --net "$net" --routes "$routes" --method "$m" --seed 1 --end 3600 --out "$dir" 2>"$dir.err" >/dev/null
    printf '| %s (TraCI) | %s |\n' "$m" "$(grep -o '[0-9]* steps/s' "$dir.err" | cut -d' ' -f1)"
done
home=$("$PY" -c "import sumo; print(sumo.SUMO_HOME)")
t0=$(date +%s.%N)
SUMO_HOME="$home" "$home/bin/sumo" -n "$net" -r "$routes" --seed 1 -b 0 -e 3600 --no-step-log true \
    --tripinfo-output "$out/alone-tripinfo.xml" >/dev/null 2>&1
t1=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "| sumo:static (SUMO alone, no TraCI) | %.0f |\n", 3600 / (b - a) }'
