#!/bin/sh
# The laminated test scene at a time step far above its stable bound, run as a batch job does:
# screen output to a file, log to a file. The run must stop with the package's message (the
# step, the particle, the stable bound) and that message must be in both files, on every
# LAMMPS version (29 Sep 2021's Error::one and MPI_Abort dropped what stdio still buffered).
#   unstable_run.sh <lmp> <ranks> <work folder> <input> <dt>
lmp=$1 np=$2 work=$3 input=$4 dt=$5
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
if [ "$np" -gt 1 ]; then
  mpirun -np "$np" "$lmp" -in "$input" -var dt "$dt" -var steps 400 -log log.unstable \
    > screen.unstable 2>&1
else
  "$lmp" -in "$input" -var dt "$dt" -var steps 400 -log log.unstable > screen.unstable 2>&1
fi
echo "lmp exited with $? (not 0 expected)"
status=0
pattern='ERROR.*particle [0-9]+ \(type [0-9]\) moved .* in step [0-9]+, more than the horizon .* times the stable bound'
for f in screen.unstable log.unstable; do
  if grep -Eq "$pattern" "$f"; then
    echo "$f: $(grep -E "$pattern" "$f" | head -1)"
  else
    echo "$f: no message of the unstable run; its end:"
    tail -5 "$f"
    status=1
  fi
  # ours, not LAMMPS's binning or another error first
  if grep -q "Too many neighbor bins\|non-finite\|not finite" "$f"; then
    echo "$f: another error came first"; status=1
  fi
done
grep -h "is .* of the smallest bound" log.unstable | head -1
exit $status
