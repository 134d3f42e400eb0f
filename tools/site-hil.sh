#!/usr/bin/env bash
# The site HIL scenarios (hil/site-scenarios/*.toml: a story of
# firmware/node/src/site_scenarios.rs on a site file, with the site's names it plays with) on the
# native site node for every shipped site they apply to, and on the emulated board
# (firmware/boards/mps2-an386 `site_hil` under QEMU, the site compiled in by build.rs from
# SOTL_SITE) for the sites in EMULATED (one board image per site; default: every shipped site
# that has a scenario file). Passes only when every scenario passes natively, every one of
# the emulated sites' scenarios passes on the board, and the board's verdict list (name, story,
# verdict, figure) is byte-identical to the native node's for the same files.
#
#   tools/site-hil.sh                  every shipped site with scenarios on the board
#   EMULATED="four-phase nema-eight-phase" tools/site-hil.sh
#   EMULATED="four-phase" tools/site-hil.sh
#
# Writes into ${SOTL_HIL_OUT:-target/site-hil}: native-all.tsv (every file), native.tsv and
# qemu.tsv (the emulated sites' files), site_hil-SITE.elf (each board image).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
t0=$(date +%s%N)
OUT=${SOTL_HIL_OUT:-$ROOT/target/site-hil}
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
HIL=$TARGET/debug/sotl-hil
# Every shipped site (firmware/sites/*.toml) that a scenario file plays on.
shipped_with_scenarios() {
  local f site
  for f in firmware/sites/*.toml; do
    site=$(basename "$f" .toml)
    grep -lq "^site = \"firmware/sites/$site.toml\"" hil/site-scenarios/*.toml && printf '%s ' "$site"
  done
  return 0
}
EMULATED=${EMULATED:-$(shipped_with_scenarios)}
BOARD=$ROOT/firmware/boards/mps2-an386
rm -rf "$OUT"
mkdir -p "$OUT"
bash "$ROOT/tools/board-deps.sh" qemu defmt-print
cargo build --quiet --locked -p sotl-hil

fail=0
echo "site-hil: === native site node, every shipped site ==="
"$HIL" site --verdicts "$OUT/native-all.tsv" hil/site-scenarios/*.toml || fail=1

emulated=()
for site in $EMULATED; do
  [ -f "firmware/sites/$site.toml" ] || { echo "site-hil: no site firmware/sites/$site.toml" >&2; exit 2; }
  # One image per site: build.rs compiles SOTL_SITE in. A target dir of its own below the board's
  # target/, so the default-site images of board-ci and hil-suite stay built.
  (cd "$BOARD" && SOTL_SITE="$ROOT/firmware/sites/$site.toml" env -u CARGO_TARGET_DIR \
    cargo build --release --locked --quiet --bin site_hil --target-dir target/site-hil)
  cp "$BOARD/target/site-hil/thumbv7em-none-eabihf/release/site_hil" "$OUT/site_hil-$site.elf"
  while IFS= read -r f; do emulated+=("$f"); done < <(grep -l "^site = \"firmware/sites/$site.toml\"" hil/site-scenarios/*.toml)
done
[ ${#emulated[@]} -gt 0 ] || { echo "site-hil: no scenario for the emulated sites ($EMULATED)" >&2; exit 1; }

echo "site-hil: === emulated board (mps2-an386 under QEMU), sites: $EMULATED ==="
"$HIL" site --verdicts "$OUT/native.tsv" "${emulated[@]}" >/dev/null || fail=1
export SOTL_HIL_ELF_DIR=$OUT SOTL_HIL_RUNNER=$ROOT/tools/qemu-run.sh
"$HIL" site --verdicts "$OUT/qemu.tsv" \
  --boot 'SOTL_QEMU_TIMEOUT=120 exec "$SOTL_HIL_RUNNER" "$SOTL_HIL_ELF_DIR/site_hil-$SOTL_HIL_SITE_NAME.elf" $SOTL_HIL_SITE_ARGS' \
  "${emulated[@]}" || fail=1

if cmp -s "$OUT/native.tsv" "$OUT/qemu.tsv"; then
  echo "site-hil: verdict lists identical (native and emulated, $(wc -l <"$OUT/qemu.tsv") scenarios)"
else
  echo "site-hil: verdict lists differ:" >&2
  diff "$OUT/native.tsv" "$OUT/qemu.tsv" >&2 || true
  fail=1
fi
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
echo "site-hil: $(wc -l <"$OUT/native-all.tsv") scenarios natively, ${#emulated[@]} on the board; took $((ms / 1000)).$(printf '%03d' $((ms % 1000))) s"
if [ "$fail" = 0 ]; then echo "site-hil: PASS"; else echo "site-hil: FAIL" >&2; fi
exit $fail
