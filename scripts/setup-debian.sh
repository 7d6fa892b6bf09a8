#!/usr/bin/env bash
# Installs what PERI-VISCO needs on Debian 12. Safe to run more than once.
#
# The LAMMPS source trees come later, from scripts/fetch-lammps.sh (called by the build), which
# keeps its deb-src lines in a private apt state derived from the machine's own Debian entry: the
# machine's sources are not changed, and no mirror is named here.
set -euo pipefail

packages=(cmake ninja-build g++ dpkg-dev libgtest-dev libgmock-dev libpng-dev libjpeg-dev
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
      echo "or: sudo apt-get install ${missing[*]}" >&2
      exit 1
    fi
    exit 0
  fi
else
  SUDO=""
fi

missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
fi
if [ ${#missing[@]} -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
