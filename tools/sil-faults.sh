#!/usr/bin/env bash
# Communication faults in the simulator: the paper's experiment B over the
# in-process virtual bus with seeded frame loss and node restarts; prints the degradation table
# of sim-host/node/README.md (means over the seeds) and exits non-zero if any run saw
# conflicting greens (the run itself fails on the first one) or failed.
#
#   tools/sil-faults.sh [TICKS] [SEEDS]      default 10000 ticks (the paper's), 3 seeds
#
# Env: CARGO_TARGET_DIR, SIL_FAULTS_METHODS (default "sotl-platoon marching"), SIL_FAULTS_CARS
# (c_max, default 1000).
set -euo pipefail
cd "$(dirname "$0")/.."
TICKS=${1:-10000}
SEEDS=${2:-3}
METHODS=${SIL_FAULTS_METHODS:-sotl-platoon marching}
CARS=${SIL_FAULTS_CARS:-1000}
cargo build --release --locked -q -p sotl-sim
SIM=${CARGO_TARGET_DIR:-target}/release/sotl-sim
FAULTS=("--frame-loss 0" "--frame-loss 0.01" "--frame-loss 0.1" "--node-restart 100:10" "--frame-loss 0.1 --node-restart 100:10")
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

echo "experiment B, c_max $CARS, $TICKS ticks, seeds 1..$SEEDS, ideal detectors, virtual bus (100 ms of bus time per tick)"
echo
echo "| method | faults | mean speed | mean wait | throughput (cars/tick) | detector timeouts | local-mode steps | lamp frames missing: held / flashing | dropped frames | yellows skipped / back to green | conflicts |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for m in $METHODS; do
  for f in "${FAULTS[@]}"; do
    : >"$tmp/rows"
    for s in $(seq 1 "$SEEDS"); do
      "$SIM" run --experiment b --method "$m" --cars "$CARS" --ticks "$TICKS" --seed "$s" --bus $f \
        >"$tmp/out" 2>"$tmp/err" || { cat "$tmp/err" >&2; echo "sil-faults: FAIL: $m $f seed $s" >&2; exit 1; }
      awk -v OFS=' ' '
        FNR == NR && $1 == "avg_speed" { speed = $2 } FNR == NR && $1 == "avg_wait" { wait = $2 }
        FNR == NR && $1 == "throughput" { thr = $2 }
        FNR != NR && $1 == "bus_nodes" { to = $2; local = $5 }
        FNR != NR && $1 == "bus_lamps" { held = $8; flash = $10 }
        FNR != NR && $1 == "bus_dropped" { drop = $2 }
        FNR != NR && $1 == "bus_safety" { conf = $2; skip = $4; back = $7 }
        END { print speed, wait, thr, to, local, held, flash, drop, skip, back, conf }' "$tmp/out" "$tmp/err" >>"$tmp/rows"
    done
    awk -v m="$m" -v f="$f" -v n="$SEEDS" '
      { for (i = 1; i <= 11; i++) s[i] += $i }
      END {
        printf "| %s | `%s` | %.4f | %.2f | %.4f | %.0f | %.0f | %.0f / %.0f | %.0f | %.0f / %.0f | %.0f |\n",
          m, f, s[1]/n, s[2]/n, s[3]/n, s[4]/n, s[5]/n, s[6]/n, s[7]/n, s[8]/n, s[9]/n, s[10]/n, s[11]
      }' "$tmp/rows"
  done
done
