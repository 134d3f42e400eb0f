# Runs inside the vcan VM (busybox sh; tools/vcan-vm.sh puts it at /t/run.sh): the SocketCAN
# backend of sotl-bus against vcan0 and can-utils. Leaves its logs in $OUT (/out/bus-check) for
# the host.
# Exit status 0 iff every step passed.
set -e
fail() { echo "BUS-CHECK FAIL: $*"; exit 1; }
C=sotl-bus-vcan-check
# raw CAN receivers bound to vcan0 (candump, our sockets)
receivers() { grep -c '^ *vcan0 .* raw$' /proc/net/can/rcvlist_all || true; }
wait_receivers() { # wait_receivers N: until N receivers are bound (at most 5 s)
  i=0; while [ "$(receivers)" -lt "$1" ]; do sleep 0.02; i=$((i+1)); [ $i -lt 250 ] || fail "no receiver on vcan0"; done
}

echo "== 1. selftest: two sockets, nonblocking, timeouts, own frames, filters"
$C selftest vcan0 || fail "selftest"

echo "== 2. cansend injects, $C receives and decodes"
FRAMES="123#DEADBEEF 12345678#0102 7FF#R 456#R3 000# 1FFFFFFF#1122334455667788 0AB#de.ad"
rm -f /tmp/rx.ready
$C rx vcan0 /tmp/rx.ready $FRAMES >"$OUT/rx.txt" 2>&1 &
rx=$!
i=0; while [ ! -f /tmp/rx.ready ]; do sleep 0.02; i=$((i+1)); [ $i -lt 250 ] || fail "rx never got ready"; done
for f in $FRAMES; do cansend vcan0 "$f"; done
rc=0; wait $rx || rc=$?
cat "$OUT/rx.txt"
[ $rc = 0 ] || fail "rx exited $rc"

echo "== 3. cansend injects catalogue messages, $C decodes them with sotl-protocol"
rm -f /tmp/rxp.ready
$C rx-protocol vcan0 /tmp/rxp.ready >"$OUT/rx-protocol.txt" 2>&1 &
rx=$!
i=0; while [ ! -f /tmp/rxp.ready ]; do sleep 0.02; i=$((i+1)); [ $i -lt 250 ] || fail "rx-protocol never got ready"; done
for f in $($C protocol-frames); do cansend vcan0 "$f"; done
rc=0; wait $rx || rc=$?
cat "$OUT/rx-protocol.txt"
[ $rc = 0 ] || fail "rx-protocol exited $rc"

echo "== 4. $C sends, candump -L captures"
n=$($C frames | wc -l)
candump -L -n "$n" -T 10000 vcan0 >"$OUT/candump.log" &
cd_pid=$!
wait_receivers 1
$C tx vcan0 "$OUT/own.log"
rc=0; wait $cd_pid || rc=$?
[ $rc = 0 ] || fail "candump exited $rc"
echo "candump captured $(wc -l <"$OUT/candump.log") of $n frames:"
cat "$OUT/candump.log"
$C verify "$OUT/candump.log" "$OUT/own.log" || fail "verify in the VM"

if [ -f /t/protocol.log ]; then
  echo "== 5. $C replays catalogue traffic (sotl-protocol encoder), candump -L captures"
  n=$(grep -c . /t/protocol.log)
  candump -L -n "$n" -T 10000 vcan0 >"$OUT/candump-protocol.log" &
  cd_pid=$!
  wait_receivers 1
  $C replay vcan0 /t/protocol.log
  rc=0; wait $cd_pid || rc=$?
  echo "candump captured $(wc -l <"$OUT/candump-protocol.log") of $n frames"
  [ $rc = 0 ] || fail "candump exited $rc"
  $C decode-protocol /t/protocol.log "$OUT/candump-protocol.log" /tmp/decoded.expect || fail "decode in the VM"
fi
echo "BUS-CHECK PASS"
