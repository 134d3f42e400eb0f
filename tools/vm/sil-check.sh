# Runs inside the vcan VM (busybox sh; tools/sil-vm.sh hands it to tools/vcan-vm.sh): the
# simulator against 100 separate sotl-node processes over vcan0, can-utils interop, and the
# throughput of the three paths. Leaves everything in $OUT (/out/sil-check) for the host.
# Exit status 0 iff every step passed.
#
# /t/sil.conf: one run per line, "NAME ARGS..." (sotl-sim run options); /t/sil.env: TICKS,
# BENCH_TICKS, BENCH_REPEATS.
set -e
fail() { echo "SIL-CHECK FAIL: $*"; exit 1; }
. /t/sil.env
now() { cut -d' ' -f1 /proc/uptime; }
receivers() { grep -c '^ *vcan0 .* raw$' /proc/net/can/rcvlist_all || true; }
wait_receivers() { # wait_receivers N: until N raw receivers are bound on vcan0 (at most 10 s)
  i=0; while [ "$(receivers)" -lt "$1" ]; do sleep 0.02; i=$((i+1)); [ $i -lt 500 ] || fail "no receiver on vcan0"; done
}
summary() { grep -v '^wall_s' "$1"; }
wait_lines() { # wait_lines FILE N: until candump wrote N lines (at most 20 s), then stop it (PID $3)
  i=0; while [ "$(wc -l <"$1")" -lt "$2" ] && [ $i -lt 1000 ]; do sleep 0.02; i=$((i+1)); done
  kill -INT "$3"; wait "$3" || true
  [ "$(wc -l <"$1")" -eq "$2" ] || fail "candump captured $(wc -l <"$1") of $2 frames in $1"
}

echo "== 1. the simulator over vcan0, 100 sotl-node processes, against the direct run"
while read -r name args; do
  [ -n "$name" ] || continue
  t=$(now)
  sotl-sim run $args --series "$OUT/$name.direct.csv" >"$OUT/$name.direct.txt" || fail "$name: direct run"
  base=$(receivers)   # candump without filters: one receiver in rcvlist_all
  candump -L -r 16777216 vcan0 >"$OUT/$name.candump.log" &
  cd_pid=$!
  wait_receivers $((base + 1))
  t1=$(now)
  sotl-sim run $args --bus socketcan:vcan0 --spawn-nodes 100 --node-bin /t/sotl-node \
    --candump "$OUT/$name.master.log" --series "$OUT/$name.bus.csv" \
    >"$OUT/$name.bus.txt" 2>"$OUT/$name.bus.err" || { cat "$OUT/$name.bus.err"; fail "$name: run over vcan0"; }
  t2=$(now)
  cat "$OUT/$name.bus.err"
  # every frame on vcan0: what the master sent plus what it received (all the nodes sent)
  total=$(awk '/^bus_frames/ {print $3 + $5}' "$OUT/$name.bus.err")
  wait_lines "$OUT/$name.candump.log" "$total" $cd_pid
  summary "$OUT/$name.direct.txt" >/tmp/a; summary "$OUT/$name.bus.txt" >/tmp/b
  cmp /tmp/a /tmp/b || { diff /tmp/a /tmp/b; fail "$name: summary over vcan0 differs from direct"; }
  cmp "$OUT/$name.direct.csv" "$OUT/$name.bus.csv" || fail "$name: series over vcan0 differs from direct"
  nodes=$(grep -c "^sotl-node .* frames sent, .* 0 dropped" "$OUT/$name.bus.err" || true)
  [ "$nodes" = 100 ] || fail "$name: $nodes of 100 node processes reported"
  echo "$name: over vcan0 byte-identical to direct (summary and series); $(wc -l <"$OUT/$name.candump.log") frames captured by candump; direct+vcan $(echo "$t $t1 $t2" | awk '{printf "%.1f s, vcan run %.1f s", $3-$1, $3-$2}')"
done </t/sil.conf

echo "== 2. interop: cansend injects a master's frames for node 1, sotl-node answers, candump captures"
sotl-node frames --nodes 1 --ticks 3 >"$OUT/interop.frames"
base=$(receivers)
sotl-node run --bus socketcan:vcan0 --nodes 1 --idle-exit-ms 20000 >/tmp/node1.ready 2>"$OUT/interop.node.err" &
node_pid=$!
i=0; while ! grep -q ready /tmp/node1.ready 2>/dev/null; do sleep 0.02; i=$((i+1)); [ $i -lt 500 ] || fail "sotl-node never got ready"; done
candump -L -r 16777216 vcan0 >"$OUT/interop.log" &
cd_pid=$!
wait_receivers $((base + 1))
for f in $(cat "$OUT/interop.frames"); do cansend vcan0 "$f"; done
rc=0; wait $node_pid || rc=$?
[ $rc = 0 ] || { cat "$OUT/interop.node.err"; fail "sotl-node exited $rc"; }
# 3 syncs and 3 detector frames injected, 3 lamp states back (no status within 3 ticks)
wait_lines "$OUT/interop.log" 9 $cd_pid
cat "$OUT/interop.log"
sotl-sim candump-decode --strict "$OUT/interop.log" >"$OUT/interop.txt" || fail "interop log does not decode cleanly"
cat "$OUT/interop.txt"
for t in 0 1 2; do
  grep -q " 101 LampState node=1 .* TickEcho=$t " "$OUT/interop.txt" || fail "no lamp state of node 1 for tick $t"
done
echo "interop: 6 injected frames answered by 3 lamp states (ticks 0, 1, 2)"

echo "== 3. throughput: direct, in-process virtual bus, vcan0 with 100 node processes, one run"
sotl-sim bench-bus --ticks "$BENCH_TICKS" --repeats "$BENCH_REPEATS" --socketcan vcan0 --spawn-nodes 100 \
  --node-bin /t/sotl-node --socketcan-ticks "$TICKS" | tee "$OUT/bench.txt" || fail "bench-bus"
echo "SIL-CHECK PASS"
