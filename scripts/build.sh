#!/usr/bin/env bash
# Sets up (Debian packages), configures and builds GraspDreamer Bench into
# build/: every target, or only the targets named (scripts/mini.sh builds
# gdbench alone, not the tests and benchmarks it does not run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
targets=()
for target in "$@"; do targets+=(--target "$target"); done
cmake --build "$root/build" -j "${GD_JOBS:-2}" "${targets[@]}"
