#!/usr/bin/env bash
# Fetches a LAMMPS source tree from Debian's source archive and prints its path.
#
#   scripts/fetch-lammps.sh 2026|2025|2021 [cache folder]
#
#   2026: LAMMPS  4 Jul 2026 (Debian unstable, sid,     lammps 20260704+dfsg-2)
#   2025: LAMMPS  4 Feb 2025 (Debian testing, trixie,   lammps 20250204+dfsg.1-2)
#   2021: LAMMPS 29 Sep 2021 (Debian 12, bookworm,      lammps 20220106.git7586adbb6a+ds1-2)
#
# The deb-src line is derived from the machine's own Debian 'deb' entry (the same mirror and key)
# and kept in a private apt state inside the cache: the machine's own sources are not changed.
# The mirror serves the upstream tarball of sid and trixie but answers 404 for their .dsc, so
# `apt-get source` exits non-zero although the tarball arrived: the tarball is unpacked here and
# its src/version.h checked. bookworm's package comes whole and dpkg-source applies Debian's
# patches, as `apt-get source lammps` always did. The unpacked tree stays in the cache
# (default ~/.cache/peri-visco, or $PERI_VISCO_CACHE): a second build fetches nothing.
set -euo pipefail

version=${1:?usage: fetch-lammps.sh 2026|2025|2021 [cache folder]}
cache=${2:-${PERI_VISCO_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/peri-visco}}

case "$version" in
  2026) suite=sid;      date=20260704; expect="4 Jul 2026" ;;
  2025) suite=trixie;   date=20250204; expect="4 Feb 2025" ;;
  2021) suite=bookworm; date=20210929; expect="29 Sep 2021" ;;
  *) echo "fetch-lammps.sh: unknown LAMMPS version '$version' (2026, 2025 or 2021)" >&2; exit 2 ;;
esac

tree=$cache/lammps-$date
have_tree() {
  grep -qs "define LAMMPS_VERSION \"$expect\"" "$tree/src/version.h" && [ -d "$tree/src/PERI" ] \
    && [ -f "$tree/cmake/CMakeLists.txt" ] && [ -f "$tree/.peri-visco-unpacked" ]
}
if have_tree; then echo "$tree"; exit 0; fi

for tool in apt-get tar; do
  command -v $tool >/dev/null 2>&1 || {
    echo "fetch-lammps.sh: $tool is missing (run scripts/setup-debian.sh)" >&2; exit 1; }
done

# the machine's own Debian entry: its URI and key (deb822 .sources, else one-line sources.list)
uri="" key=""
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  read -r uri key < <(awk 'BEGIN{RS=""; FS="\n"}
    { deb=0; debian=0; u=""; k=""
      for (i=1;i<=NF;i++) {
        if ($i ~ /^Types:/ && $i ~ /(^|[ \t])deb([ \t]|$)/) deb=1
        if ($i ~ /^Suites:/ && $i ~ /bookworm|bullseye|trixie|forky|sid|stable|testing/ &&
            $i !~ /security/) debian=1
        if ($i ~ /^URIs:/) { split($i, a, /[ \t]+/); u=a[2] }
        if ($i ~ /^Signed-By:/) { split($i, b, /[ \t]+/); k=b[2] }
      }
      if (deb && debian && u != "") { print u, k; exit } }' "$f") || true
  [ -n "$uri" ] && break
done
if [ -z "$uri" ] && [ -f /etc/apt/sources.list ]; then
  uri=$(awk '$1=="deb" && $0 !~ /security/ {
               for (i=2;i<=NF;i++) if ($i ~ /^[a-z]+:\/\//) { print $i; exit } }' \
        /etc/apt/sources.list)
fi
if [ -z "$uri" ]; then
  echo "fetch-lammps.sh: found no Debian 'deb' entry to take the mirror from; pass" \
       "-D LAMMPS_SOURCE_DIR=<a LAMMPS tree> instead" >&2
  exit 1
fi
[ -z "$key" ] && [ -f /usr/share/keyrings/debian-archive-keyring.gpg ] &&
  key=/usr/share/keyrings/debian-archive-keyring.gpg

state=$cache/apt-state
download=$cache/download/$suite
mkdir -p "$state/lists/partial" "$download"
options="${key:+[signed-by=$key] }"
echo "deb-src ${options}$uri $suite main" > "$state/$suite.list"
apt=(apt-get -o "Dir::Etc::sourcelist=$state/$suite.list" -o Dir::Etc::sourceparts=-
     -o "Dir::State::Lists=$state/lists-$suite" -o "Dir::Cache=$state/cache")
mkdir -p "$state/lists-$suite/partial" "$state/cache/archives/partial"

orig() { ls "$download"/lammps_*.orig.tar.* 2>/dev/null | head -1 || true; }
if [ -z "$(orig)" ]; then
  echo "fetch-lammps.sh: downloading Debian $suite's LAMMPS source package into $download" >&2
  "${apt[@]}" update >&2
  # sid and trixie: the .dsc answers 404 and apt exits non-zero after the tarball arrived
  (cd "$download" && "${apt[@]}" source --download-only "lammps/$suite" >&2) || true
fi
tarball=$(orig)
if [ -z "$tarball" ]; then
  echo "fetch-lammps.sh: no LAMMPS source tarball arrived from Debian $suite" >&2
  exit 1
fi

rm -rf "$tree" "$tree.tmp"
mkdir -p "$tree.tmp"
dsc=$(ls "$download"/lammps_*.dsc 2>/dev/null | head -1 || true)
if [ -n "$dsc" ] && command -v dpkg-source >/dev/null 2>&1; then
  # a whole source package (bookworm): unpacked with Debian's patches
  (cd "$tree.tmp" && dpkg-source --no-check -x "$dsc" unpacked >&2)
  mv "$tree.tmp/unpacked" "$tree"
  rm -rf "$tree.tmp"
else
  tar -xf "$tarball" -C "$tree.tmp"
  # the tarball holds the tree at its top (sid) or in one folder (trixie)
  if [ -d "$tree.tmp/src" ]; then
    mv "$tree.tmp" "$tree"
  else
    top=$(find "$tree.tmp" -mindepth 1 -maxdepth 1 -type d | head -1)
    mv "$top" "$tree"
    rm -rf "$tree.tmp"
  fi
fi
if ! grep -qs "define LAMMPS_VERSION \"$expect\"" "$tree/src/version.h"; then
  echo "fetch-lammps.sh: $tree/src/version.h does not say $expect:" >&2
  grep -s "define LAMMPS_VERSION" "$tree/src/version.h" >&2 || true
  exit 1
fi
touch "$tree/.peri-visco-unpacked"
echo "$tree"
