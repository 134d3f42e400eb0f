#!/usr/bin/env bash
# Installs what the test suite needs on a fresh machine of this kind (Debian bookworm).
#
#   tools/install-deps.sh            installs every package listed below (root), or names them and exits 3
#
# QEMU comes from bookworm-backports (10.x, matching the machine's preinstalled qemu-utils; the
# bookworm 7.2 package would remove it). The backports source is derived from the machine's own
# Debian source file, so no mirror is named here.
set -euo pipefail

# package  command-that-proves-it-is-installed
APT_PACKAGES=(
  "qemu-system-arm:qemu-system-arm"
  "qemu-system-x86:qemu-system-x86_64"
  "cpio:cpio"
  # drives `sotl-sim watch` in a terminal of a fixed size (tools/watch-tmux-test.sh)
  "tmux:tmux"
  # compiles sotl-sumo's C++ shim over libsumo (the SUMO tier builds it with --features libsumo)
  "g++:g++"
)
BACKPORTS=(qemu-system-arm qemu-system-x86)

missing=()
for entry in "${APT_PACKAGES[@]}"; do
  pkg=${entry%%:*}; cmd=${entry##*:}
  command -v "$cmd" >/dev/null 2>&1 || missing+=("$pkg")
done
((${#missing[@]})) || exit 0

if [ "$(id -u)" != 0 ]; then
  echo "install-deps: missing Debian packages: ${missing[*]}" >&2
  echo "install-deps: run as root, or: apt-get install -t bookworm-backports ${missing[*]}" >&2
  exit 3
fi

add_backports() {
  local src=/etc/apt/sources.list.d/debian.sources out=/etc/apt/sources.list.d/sotl-backports.sources
  grep -rqs 'bookworm-backports' /etc/apt/sources.list /etc/apt/sources.list.d/ && return 0
  if [ -f "$src" ]; then
    # the main archive's stanza, with its suites replaced by bookworm-backports
    awk 'BEGIN{RS="";ORS="\n\n"} /debian-security/{next} {print; exit}' "$src" \
      | sed -e 's/^Suites:.*/Suites: bookworm-backports/' >"$out"
  elif [ -f /etc/apt/sources.list ]; then
    awk '$1=="deb" && $3=="bookworm" {$3="bookworm-backports"; print; exit}' /etc/apt/sources.list \
      >/etc/apt/sources.list.d/sotl-backports.list
  fi
}

echo "install-deps: installing ${missing[*]}" >&2
add_backports
export DEBIAN_FRONTEND=noninteractive
apt-get update -q >/tmp/sotl-apt.log 2>&1 || { cat /tmp/sotl-apt.log >&2; exit 2; }
bp=(); plain=()
for p in "${missing[@]}"; do
  if printf '%s\n' "${BACKPORTS[@]}" | grep -qx "$p"; then bp+=("$p"); else plain+=("$p"); fi
done
if ((${#plain[@]})); then
  apt-get install -y -q --no-install-recommends "${plain[@]}" >>/tmp/sotl-apt.log 2>&1 || { tail -30 /tmp/sotl-apt.log >&2; exit 2; }
fi
if ((${#bp[@]})); then
  apt-get install -y -q --no-install-recommends -t bookworm-backports "${bp[@]}" >>/tmp/sotl-apt.log 2>&1 || { tail -30 /tmp/sotl-apt.log >&2; exit 2; }
fi
echo "install-deps: done" >&2
