#!/usr/bin/env bash
# Sets up (Debian packages), configures and builds GraspDreamer Bench into build/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$root/build" -j "${GD_JOBS:-2}"
