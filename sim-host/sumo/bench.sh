#!/usr/bin/env bash
# Benchmark (run by hand, not a test): simulation steps per second on the one-way 10x10 grid
# (3600 one-second steps, 300 vehicles an hour per street, seed 1) with every light driven by
# the project's sotl-platoon over TraCI, against SUMO running its own static and actuated
# programs (through the same TraCI stepping, a simulated minute per exchange), and SUMO alone
# without TraCI. Two figures per run: steps per wall-clock second of the stepping, and steps per
# CPU second of the whole run (both processes, start-up and output included), which a loaded
# machine disturbs less.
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
TIMEFORMAT='%U %S'
cpu_rate() { awk -v t="$1" 'BEGIN { split(t, x, " "); printf "%.0f", 3600 / (x[1] + x[2]) }'; }
printf '| controller | steps per wall second | steps per CPU second |\n|---|---|---|\n'
for m in sotl-platoon sumo:static sumo:actuated; do
    dir="$out/bench-${m/:/-}"
    cpu=$( { time "$bin" --python "$PY" run --net "$net" --routes "$routes" --method "$m" --seed 1 --end 3600 \
        --out "$dir" 2>"$dir.err" >/dev/null; } 2>&1 )
    printf '| %s (TraCI) | %s | %s |\n' "$m" "$(grep -o '[0-9]* steps/s' "$dir.err" | cut -d' ' -f1)" "$(cpu_rate "$cpu")"
done
home=$("$PY" -c "import sumo; print(sumo.SUMO_HOME)")
cpu=$( { time SUMO_HOME="$home" "$home/bin/sumo" -n "$net" -r "$routes" --seed 1 -b 0 -e 3600 --no-step-log true \
    --tripinfo-output "$out/alone-tripinfo.xml" >/dev/null 2>&1; } 2>&1 )
printf '| sumo:static (SUMO alone, no TraCI) | | %s |\n' "$(cpu_rate "$cpu")"
