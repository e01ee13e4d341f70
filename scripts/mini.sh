#!/usr/bin/env bash
# Sets up, builds, and runs the main job on the embedded mini suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh"
out=${1:-$root/out/mini}
"$root/build/bin/gdbench" assets make-mini "$out/assets"
"$root/build/bin/gdbench" assets inspect "$out/assets"
