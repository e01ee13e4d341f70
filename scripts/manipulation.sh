#!/usr/bin/env bash
# The post-grasp manipulation figures of README.md and docs/manipulation.md:
# benchmarks/manipulation.yaml with SEEDS synthetic demonstrations per
# (task, profile) on Allegro, Shadow and the 2F-85 (Table IV's layout and
# each trial's outcome), then ROLLOUTS successful rollouts of a task written
# as a robomimic-style HDF5 file (its size and export time), checked by
# Debian's h5py (tests/results/robomimic_check.py).
#
#   bash scripts/manipulation.sh [OUT [SEEDS [ROLLOUTS [TASK [HAND]]]]]
# Defaults: out/manipulation, 5, 50, pick_up_bottle, shadow.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/manipulation}
seeds=${2:-5}
rollouts=${3:-50}
task=${4:-pick_up_bottle}
hand=${5:-shadow}
bash "$root/scripts/build.sh" gdbench
gdbench=$root/build/bin/gdbench
rm -rf "$out/run" "$out/$task.hdf5"
mkdir -p "$out"
"$gdbench" run "$root/benchmarks/manipulation.yaml" "seeds=$seeds" --out "$out/run" \
  --threads "${GD_JOBS:-2}" --no-progress > "$out/run.log" 2>&1
echo "Table IV layout ($seeds demonstrations per task and profile):"
"$gdbench" report "$out/run" --layout manipulation
echo
echo "Outcomes (hand, demonstrations, task, outcome, trials):"
/usr/bin/python3 - "$out/run/results.sqlite" <<'PY'
import sqlite3, sys
rows = sqlite3.connect(sys.argv[1]).execute(
    "select hand, demos, task, outcome, count(*) from trials "
    "group by hand, demos, task, outcome order by hand, demos, task, outcome")
print("| Hand | Demonstrations | Task | Outcome | Trials |")
print("| :--- | :--- | :--- | :--- | ---: |")
for r in rows:
    print("| " + " | ".join(str(v) for v in r) + " |")
PY
echo
echo "Export: $rollouts successful rollouts of $task by $hand"
"$gdbench" export "$root/benchmarks/manipulation.yaml" --task "$task" --hand "$hand" \
  --rollouts "$rollouts" --out "$out/$task.hdf5" 2> "$out/export.log"
/usr/bin/python3 "$root/tests/results/robomimic_check.py" "$out/$task.hdf5" \
  --demos "$rollouts" --image-key agentview_image
