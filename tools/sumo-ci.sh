#!/usr/bin/env bash
# A short SUMO co-simulation against the real SUMO of the project's virtual environment
# (tools/python-env.sh), every light driven by the firmware's phase controller:
# - the two-way 3x3 grid with left-turn lanes (four signal groups, four phases a light) for 300
#   simulated seconds: two of the project's methods and SUMO's static and sotl_platoon, one
#   seed; a state the site monitor rejects fails the run (sotl-sumo exits non-zero), and every
#   run must report its 2700 checked states; results.csv must be complete;
# - the same light control over the in-process virtual CAN bus: the pushed states (their
#   digest) and SUMO's results must equal the direct run's, for sotl-platoon and for
#   max-pressure (exit loops and the next lights' approach counts);
# - the direct max-pressure run's event log, read by PyPI's atspm (tools/atspm_report.py):
#   its terminations must count every phase end of the log, its actuations every
#   detector-on event, and every phase end must have its annotated reason;
# - one 0.1 s-step run on the one-way 3x3 grid;
# - the libsumo backend (SUMO in the same process, --features libsumo) against the TCP backend:
#   300 s of grid4x4 and of the two-way 3x3 grid, several methods, the same digest, results,
#   trip file and event log (tests/libsumo_backend.rs, about 15 s).
#
#   tools/sumo-ci.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
PY=$(bash tools/python-env.sh)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cargo build -q --locked -p sotl-sumo --features libsumo
bin="$root/target/debug/sotl-sumo"
fail() { echo "sumo-ci: FAIL: $*" >&2; exit 1; }

"$bin" --python "$PY" two-way-grid --size 3 --veh-per-hour 400 --end 300 --out "$tmp" >/dev/null
net="$tmp/twoway3.net.xml"; routes="$tmp/twoway3.rou.xml"
"$bin" --python "$PY" compare --net "$net" --routes "$routes" \
    --methods sotl-platoon,cut-off --sumo-types static,sotl_platoon --seeds 1 --begin 0 --end 300 \
    --out "$tmp/compare" >"$tmp/compare.out" 2>"$tmp/compare.err" || { cat "$tmp/compare.err" >&2; exit 1; }
for m in sotl-platoon cut-off; do
    grep -q "^$m seed 1: .* 2700 states checked by the site monitor, no conflict" "$tmp/compare.err" \
        || { cat "$tmp/compare.err" >&2; fail "$m did not report 2700 checked states"; }
done
csv="$tmp/compare/results.csv"
header='network,controller,seed,trips,mean_travel_time,mean_time_loss,mean_waiting_time,mean_stops,teleports,throughput,unfinished,mean_depart_delay,p95_time_loss'
[ "$(head -1 "$csv")" = "$header" ] || fail "results.csv header: $(head -1 "$csv")"
awk -F, -v want="twoway3,sotl-platoon twoway3,cut-off twoway3,sumo:static twoway3,sumo:sotl_platoon" '
    NR > 1 { if (NF != 13) { print "sumo-ci: FAIL: row " NR " has " NF " fields" > "/dev/stderr"; bad = 1 }
             if ($4 <= 0) { print "sumo-ci: FAIL: no finished trip in row " NR > "/dev/stderr"; bad = 1 }
             seen[$1 "," $2] = 1; rows++ }
    END { n = split(want, w, " "); for (i = 1; i <= n; i++) if (!(w[i] in seen)) { print "sumo-ci: FAIL: no row for " w[i] > "/dev/stderr"; bad = 1 }
          if (rows != n) { print "sumo-ci: FAIL: " rows " rows, expected " n > "/dev/stderr"; bad = 1 }
          exit bad }' "$csv"
ls "$tmp/compare/figures/time_loss_twoway3.png" "$tmp/compare/figures/time_loss_twoway3.svg" >/dev/null \
    || fail "no figure of the comparison"
cat "$csv"

digest() { grep -o 'digest [0-9a-f]*' "$1"; }
for method in sotl-platoon max-pressure; do
    for bus in direct virtual; do
        log=()
        [ "$bus" = direct ] && [ "$method" = max-pressure ] && log=(--event-log "$tmp/$method-$bus/log.csv")
        "$bin" --python "$PY" run --net "$net" --routes "$routes" --method "$method" --bus "$bus" \
            --seed 2 --begin 0 --end 300 --out "$tmp/$method-$bus" "${log[@]}" >/dev/null 2>"$tmp/$method-$bus.err" \
            || { cat "$tmp/$method-$bus.err" >&2; exit 1; }
        grep -q '300 steps in .* 2700 checked by the site monitor, no conflict' "$tmp/$method-$bus.err" \
            || { cat "$tmp/$method-$bus.err" >&2; fail "the $method $bus run did not check every state"; }
    done
    d="$tmp/$method-direct"; v="$tmp/$method-virtual"
    [ "$(digest "$d.err")" = "$(digest "$v.err")" ] \
        || fail "$method: virtual bus pushed other states: $(digest "$v.err") against $(digest "$d.err")"
    [ "$(tail -1 "$d/results.csv")" = "$(tail -1 "$v/results.csv")" ] \
        || fail "$method: virtual bus results differ: $(tail -1 "$v/results.csv") against $(tail -1 "$d/results.csv")"
    echo "sumo-ci: $method: virtual bus = direct ($(digest "$d.err"))" >&2
done

events="$tmp/max-pressure-direct/log.csv"
"$PY" - "$events" <<'PY' || fail "atspm does not read the SUMO event log as the log has it"
import csv, sys
from pathlib import Path
sys.path.insert(0, "tools")
from atspm_report import aggregate
events = Path(sys.argv[1])
with events.open() as f:
    rows = list(csv.DictReader(f))
ends = sum(r["EventId"] == "7" for r in rows)
ons = sum(r["EventId"] == "82" for r in rows)
with events.with_name(events.stem + ".annotations.csv").open() as f:
    notes = sum(1 for _ in csv.DictReader(f))
m = aggregate(events)
print(f"sumo-ci: atspm on the SUMO log: {m['terminations']} terminations of {ends} phase ends, "
      f"{m['actuations']} actuations of {ons} detector-on events, {notes} reasons, "
      f"{100 * m['percent_aog']:.1f} % arrivals on green, {m['split_failures']} split failures", file=sys.stderr)
ok = ends > 0 and ons > 0 and m["terminations"] == ends and m["actuations"] == ons and notes == ends
sys.exit(0 if ok else 1)
PY

"$bin" --python "$PY" grid --size 3 --veh-per-hour 600 --end 300 --out "$tmp" >/dev/null
"$bin" --python "$PY" run --net "$tmp/grid3.net.xml" --routes "$tmp/grid3.rou.xml" --method sotl-platoon \
    --step 0.1 --seed 1 --begin 0 --end 300 --out "$tmp/step01" >/dev/null 2>"$tmp/step01.err" \
    || { cat "$tmp/step01.err" >&2; exit 1; }
grep -q '3000 steps in .* 27000 checked by the site monitor, no conflict' "$tmp/step01.err" \
    || { cat "$tmp/step01.err" >&2; fail "the 0.1 s run did not check every state"; }
tail -1 "$tmp/step01.err"

SOTL_PYTHON="$PY" cargo test -q --locked -p sotl-sumo --features libsumo --test libsumo_backend -- --nocapture \
    >"$tmp/libsumo.out" 2>&1 || { cat "$tmp/libsumo.out" >&2; fail "the libsumo backend does not run as the TCP backend does"; }
! grep -q SKIPPED "$tmp/libsumo.out" || { cat "$tmp/libsumo.out" >&2; fail "the libsumo tests were skipped"; }
echo "sumo-ci: libsumo = tcp: $(grep '^test result' "$tmp/libsumo.out")" >&2
echo "sumo-ci: ok" >&2
