#!/usr/bin/env bash
# Sets up, builds, and runs the main job on the embedded mini suite: every
# built-in hand grasps every mini object for each of its tasks, each grasp is
# tested in simulation, and the table is printed. Re-running resumes.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh" gdbench
out=${1:-$root/out/mini}
"$root/build/bin/gdbench" run "$root/benchmarks/mini.yaml" --out "$out" --threads "${GD_JOBS:-2}" --columns hand
