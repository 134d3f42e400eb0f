#!/usr/bin/env bash
# A short SUMO co-simulation against the real SUMO of the project's virtual environment
# (tools/python-env.sh): the one-way 3x3 grid for 300 simulated seconds, two of the project's
# methods and SUMO's static programs, one seed; then one 0.1 s-step run. A state that the
# conflict monitor rejects fails the run (sotl-sumo exits non-zero); the script also checks that
# every run reports its checked states and that results.csv is complete.
#
#   tools/sumo-ci.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
PY=$(bash tools/python-env.sh)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cargo build -q --locked -p sotl-sumo
bin="$root/target/debug/sotl-sumo"

"$bin" --python "$PY" grid --size 3 --veh-per-hour 600 --end 300 --out "$tmp" >/dev/null
"$bin" --python "$PY" compare --net "$tmp/grid3.net.xml" --routes "$tmp/grid3.rou.xml" \
    --methods sotl-platoon,cut-off --sumo-types static --seeds 1 --begin 0 --end 300 \
    --out "$tmp/compare" >"$tmp/compare.out" 2>"$tmp/compare.err" || { cat "$tmp/compare.err" >&2; exit 1; }
for m in sotl-platoon cut-off; do
    grep -q "^$m seed 1: .* 2700 states checked by the conflict monitor, no conflict" "$tmp/compare.err" \
        || { echo "sumo-ci: FAIL: $m did not report 2700 checked states" >&2; cat "$tmp/compare.err" >&2; exit 1; }
done
csv="$tmp/compare/results.csv"
header='network,controller,seed,trips,mean_travel_time,mean_time_loss,mean_waiting_time,mean_stops,teleports,throughput,unfinished,mean_depart_delay,p95_time_loss'
[ "$(head -1 "$csv")" = "$header" ] || { echo "sumo-ci: FAIL: results.csv header: $(head -1 "$csv")" >&2; exit 1; }
awk -F, -v want="grid3,sotl-platoon grid3,cut-off grid3,sumo:static" '
    NR > 1 { if (NF != 13) { print "sumo-ci: FAIL: row " NR " has " NF " fields" > "/dev/stderr"; bad = 1 }
             if ($4 <= 0) { print "sumo-ci: FAIL: no finished trip in row " NR > "/dev/stderr"; bad = 1 }
             seen[$1 "," $2] = 1; rows++ }
    END { n = split(want, w, " "); for (i = 1; i <= n; i++) if (!(w[i] in seen)) { print "sumo-ci: FAIL: no row for " w[i] > "/dev/stderr"; bad = 1 }
          if (rows != n) { print "sumo-ci: FAIL: " rows " rows, expected " n > "/dev/stderr"; bad = 1 }
          exit bad }' "$csv"
cat "$csv"

"$bin" --python "$PY" run --net "$tmp/grid3.net.xml" --routes "$tmp/grid3.rou.xml" --method sotl-platoon \
    --step 0.1 --seed 1 --begin 0 --end 300 --out "$tmp/step01" >/dev/null 2>"$tmp/step01.err" \
    || { cat "$tmp/step01.err" >&2; exit 1; }
grep -q '3000 steps in .* 27000 checked by the conflict monitor, no conflict' "$tmp/step01.err" \
    || { echo "sumo-ci: FAIL: the 0.1 s run did not check every state" >&2; cat "$tmp/step01.err" >&2; exit 1; }
tail -1 "$tmp/step01.err"
echo "sumo-ci: ok" >&2
