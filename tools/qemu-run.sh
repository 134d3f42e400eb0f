#!/usr/bin/env bash
# Boots one firmware ELF on the emulated MPS2-AN386 board (qemu-system-arm, Cortex-M4F) and
# decodes its defmt log; the firmware's semihosting exit code becomes this script's exit code.
# It is the cargo runner of firmware/boards/mps2-an386 (`cargo run --release --bin selftest`).
#
#   tools/qemu-run.sh ELF [ARG...]      ARGs reach the firmware as its semihosting command line
#
# Environment:
#   SOTL_QEMU_TIMEOUT=SECONDS  wall-clock limit (default 60): a hung firmware fails, exit 124
#   SOTL_SLCAN_SOCK=PATH       serve UART0 (the SLCAN link) on a unix socket at PATH; QEMU waits
#                              for the client before the firmware starts (default: UART0 unused)
#   SOTL_QEMU_ICOUNT=OPTS      `-icount OPTS`, e.g. `shift=0` (one instruction = 1 ns virtual)
#   SOTL_DEFMT_RAW=PATH        also keep the raw defmt stream in PATH
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)

elf=${1:?usage: tools/qemu-run.sh ELF [ARG...]}
shift
[ -f "$elf" ] || { echo "qemu-run: no such ELF: $elf" >&2; exit 2; }

bash "$ROOT/tools/board-deps.sh" qemu defmt-print

# The semihosting command line: argv[0] is the binary's name, then the caller's ARGs
# (a comma inside a QEMU option value is written twice).
semi="enable=on,target=native,arg=$(basename "$elf")"
for a in "$@"; do semi+=",arg=${a//,/,,}"; done

serial=(-serial null)
if [ -n "${SOTL_SLCAN_SOCK:-}" ]; then
  serial=(-chardev "socket,id=slcan,path=$SOTL_SLCAN_SOCK,server=on,wait=on" -serial chardev:slcan)
fi
icount=()
[ -n "${SOTL_QEMU_ICOUNT:-}" ] && icount=(-icount "$SOTL_QEMU_ICOUNT")

raw=${SOTL_DEFMT_RAW:-/dev/null}
set +e
timeout --foreground -k 5 "${SOTL_QEMU_TIMEOUT:-60}" \
  qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none \
    "${serial[@]}" "${icount[@]}" -semihosting-config "$semi" -kernel "$elf" \
  | tee "$raw" | defmt-print -e "$elf"
status=("${PIPESTATUS[@]}")
set -e
rc=${status[0]}
if [ "$rc" = 124 ]; then
  echo "qemu-run: $(basename "$elf") did not finish within ${SOTL_QEMU_TIMEOUT:-60} s (timeout)" >&2
elif [ "${status[2]}" != 0 ] && [ "$rc" = 0 ]; then
  echo "qemu-run: defmt-print failed (${status[2]})" >&2
  rc=${status[2]}
fi
exit "$rc"
