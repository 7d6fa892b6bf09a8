#!/usr/bin/env bash
# The main job: install what is missing, build, and run the default scene.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/setup-debian.sh"
"$top/scripts/build.sh" --target lmp --target peri-visco-plugin
scene=${1:-lg-beam}
cd "$top/examples/$scene"
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
"$top/build/lmp" -in "in.$scene" -log "log.$scene"
echo "Outputs of $scene are in examples/$scene (see its README.md)."
