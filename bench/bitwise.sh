#!/usr/bin/env bash
# Dumps the final state (id, x, v, f, damage at %.17g, sorted by id) of the benchmark scenes with
# both styles, for comparing two builds bit for bit:
#
#   bench/bitwise.sh <lmp> <output folder>
#   diff -r <output folder of build A> <output folder of build B>
#
# Scenes: LAMMPS's examples/peri cylinder (1000 steps, fragmenting) with peri/lps-tc and
# peri/lps-visco, on 1 and 2 ranks, the same with the general Prony series (two terms; on 1 rank
# also kernel generic and surface pals-theta), and the small laminated block of bench/in.block
# (100 steps) with both styles, its PVB also with the general series. The dumps hold no times or
# versions: equal files are equal states.
set -euo pipefail
lmp=$(realpath "${1:?usage: bitwise.sh <lmp> <output folder>}")
out=${2:?usage: bitwise.sh <lmp> <output folder>}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
out=$(realpath "$out")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
final_dump='write_dump all custom ${final} id x y z vx vy vz fx fy fz c_1 modify sort id format float %.17g'
for scene in cylinder block; do
  # the scene with the final dump after its run(s)
  sed -e '/^jump/d' "$here/in.$scene" > "$work/in.$scene"
  echo "$final_dump" >> "$work/in.$scene"
done

K=14.9e9 G=14.9e9 D=0.0015001 S0=0.0005
KG=41.111e9 GG=30.833e9 KP=263.33e6 GP=5.3020e6 DB=0.0030001
run() {    # name ranks scene variables...
  local name=$1 np=$2 scene=$3
  shift 3
  local cmd=("$lmp" -in "$work/in.$scene" -log none -screen none -var final "$out/$name.dump" "$@")
  if [ "$np" -gt 1 ]; then cmd=(mpirun -np "$np" --oversubscribe "${cmd[@]}"); fi
  (cd "$work" && "${cmd[@]}")
  echo "$name: $(wc -l < "$out/$name.dump") lines"
}
for np in 1 2; do
  run cylinder-tc-np$np $np cylinder -var pairstyle peri/lps-tc \
    -var paircoeff "bulk $K shear $G horizon $D s0t $S0"
  run cylinder-visco-np$np $np cylinder -var pairstyle peri/lps-visco \
    -var paircoeff "bulk $K shear $G horizon $D s0t $S0 lambda 0.5 tau 0.001"
  run cylinder-prony2-np$np $np cylinder -var pairstyle peri/lps-visco \
    -var paircoeff "bulk $K shear $G horizon $D s0t $S0 prony 0.3 0.001 prony 0.2 0.005"
done
for keywords in "kernel generic" "surface pals-theta"; do
  run "cylinder-prony2-${keywords// /-}" 1 cylinder -var pairstyle "peri/lps-visco $keywords" \
    -var paircoeff "bulk $K shear $G horizon $D s0t $S0 prony 0.3 0.001 prony 0.2 0.005"
done
run block-tc 1 block -var pairstyle peri/lps-tc -var steps 100 \
  -var glass "bulk $KG shear $GG horizon $DB s0t 1e-4 density 2500" \
  -var pvb "bulk $KP shear $GP horizon $DB density 1000" -var interface bonded
run block-visco 1 block -var pairstyle peri/lps-visco -var steps 100 \
  -var glass "bulk $KG shear $GG horizon $DB s0t 1e-4 density 2500" \
  -var pvb "bulk $KP shear $GP horizon $DB lambda 0.5 tau 2e-4 density 1000" \
  -var interface bonded
run block-prony2 1 block -var pairstyle peri/lps-visco -var steps 100 \
  -var glass "bulk $KG shear $GG horizon $DB s0t 1e-4 density 2500" \
  -var pvb "bulk $KP shear $GP horizon $DB prony 0.3 2e-4 prony 0.2 1e-3 density 1000" \
  -var interface bonded
