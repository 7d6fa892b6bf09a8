#!/usr/bin/env bash
# Installs what PERI-VISCO needs on Debian 12 and makes Debian's LAMMPS source package reachable.
#
# The deb-src entry is derived from the machine's own Debian 'deb' entries (deb822 .sources files
# or one-line sources.list), so no mirror is named here. Safe to run more than once.
set -euo pipefail

packages=(cmake ninja-build g++ dpkg-dev libgtest-dev libpng-dev libjpeg-dev
          libopenmpi-dev openmpi-bin ccache python3-matplotlib time clang libclang-rt-14-dev)

if [ "$(id -u)" -ne 0 ]; then
  SUDO=""
  if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then SUDO="sudo"; fi
  if [ -z "$SUDO" ]; then
    missing=()
    for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
    if [ ${#missing[@]} -gt 0 ]; then
      echo "setup-debian.sh: not root; ask an administrator to run:" >&2
      echo "  sudo $0" >&2
      echo "or: sudo apt-get install ${missing[*]} (plus a deb-src entry for 'apt-get source lammps')" >&2
      exit 1
    fi
    exit 0
  fi
else
  SUDO=""
fi

have_debsrc() {
  grep -hsE '^[[:space:]]*deb-src[[:space:]]' /etc/apt/sources.list /etc/apt/sources.list.d/*.list \
    | grep -q . && return 0
  grep -hsE '^[[:space:]]*Types:.*deb-src' /etc/apt/sources.list.d/*.sources | grep -q . && return 0
  return 1
}

added_src=0
if ! have_debsrc; then
  out=/etc/apt/sources.list.d/peri-visco-deb-src.sources
  : > "$out.tmp"
  # deb822 files: copy each stanza whose Types has 'deb' and whose URIs look like Debian's archive
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk 'BEGIN{RS=""; FS="\n"}
         { deb=0; debian=0
           for (i=1;i<=NF;i++) {
             if ($i ~ /^Types:/ && $i ~ /(^|[ \t])deb([ \t]|$)/) deb=1
             if ($i ~ /^Suites:/ && $i ~ /bookworm|bullseye|trixie|stable/) debian=1
           }
           if (deb && debian) {
             for (i=1;i<=NF;i++) {
               if ($i ~ /^Types:/) print "Types: deb-src"; else if ($i !~ /^#/) print $i
             }
             print ""
           } }' "$f" >> "$out.tmp"
  done
  if [ -s "$out.tmp" ]; then
    mv "$out.tmp" "$out"
    added_src=1
  else
    rm -f "$out.tmp"
    # one-line format
    if [ -f /etc/apt/sources.list ] && grep -qE '^[[:space:]]*deb[[:space:]]' /etc/apt/sources.list; then
      grep -E '^[[:space:]]*deb[[:space:]]' /etc/apt/sources.list | grep -v -- '-security' \
        | sed -E 's/^([[:space:]]*)deb([[:space:]])/\1deb-src\2/' \
        > /etc/apt/sources.list.d/peri-visco-deb-src.list
      added_src=1
    else
      echo "setup-debian.sh: found no Debian 'deb' entry to derive a deb-src entry from" >&2
      exit 1
    fi
  fi
  echo "setup-debian.sh: added a deb-src entry derived from the existing Debian entries"
fi

missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ] || [ "$added_src" -eq 1 ]; then
  $SUDO apt-get update -qq
fi
if [ ${#missing[@]} -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
