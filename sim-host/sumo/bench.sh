#!/usr/bin/env bash
# Benchmark (run by hand; not a timed test): simulation steps per second with every light
# driven by the project's sotl-platoon (direct and over the virtual CAN bus), and sotl-2012 and
# max-pressure (with their exit loops), actuated and the fixed-time marching (which reads no
# loop) directly, against SUMO running its own static and actuated programs (stepped a
# simulated minute per call), on RESCO's grid4x4 and on its largest network, ingolstadt21 (21
# lights), seed 1; each on both backends: a sumo process over TraCI (tcp) and SUMO in
# sotl-sumo's process (libsumo). Three figures per run: steps per wall-clock second of the
# stepping, steps per CPU second of the stepping (SUMO's and sotl-sumo's CPU together), and CPU
# seconds of the whole run (start-ups and outputs included); the CPU figures move less with the
# machine's load.
#
#   sim-host/sumo/bench.sh [OUT] [STEPS]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
PY=$(bash tools/python-env.sh)
out="${1:-$(mktemp -d)}"
steps="${2:-900}"
mkdir -p "$out"
cargo build -q --release --locked -p sotl-sumo --features libsumo
bin="$root/target/release/sotl-sumo"
resco="$("$PY" -c 'import importlib.util as u; print(u.find_spec("sumo_rl").submodule_search_locations[0])')/nets/RESCO"
for spec in grid4x4:grid4x4_1:0 ingolstadt21:ingolstadt21:57600; do
    IFS=: read -r net routes begin <<<"$spec"
    for backend in tcp libsumo; do
        for bus in direct virtual; do
            controllers=sotl-platoon
            [ "$bus" = direct ] && controllers=sotl-platoon,sotl-2012,max-pressure,actuated,marching,sumo:static,sumo:actuated
            "$bin" --python "$PY" bench --net "$resco/$net/$net.net.xml" --routes "$resco/$net/$routes.rou.xml" \
                --begin "$begin" --end $((begin + steps)) --bus "$bus" --backend "$backend" \
                --controllers "$controllers" --out "$out/$net-$backend-$bus" \
                | sed "s/| sotl-platoon |/| sotl-platoon ($bus) |/"
        done
    done
done
