#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite. Tests that need ../shared/data
# skip themselves, with a message, when it is absent.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh"
cd "$root/build"
ctest -j "${GD_JOBS:-2}" --output-on-failure "$@"
