#!/usr/bin/env bash
# The sweep that chose the protocol's squeeze (docs/protocols.md, "The
# squeeze"): DexGraspNet's released ShadowHand grasps of the sample objects
# (benchmarks/dexgraspnet_sample.yaml, 60 grasps per object, needs
# ../shared/data) and the same with the palm 3 cm back, under `dexgraspnet`
# with each squeeze setting. Prints one line per setting: released held,
# palm-back held (the same trials), the 50th and 95th percentile over the
# released grasps of the largest joint change the squeeze asked (rad), and
# the verdicts that flipped against today's least-norm solve (released
# grasps, both ways).
#
#   bash scripts/squeeze_sweep.sh [OUT [SETTING...]]
# SETTING: comma-separated protocol overrides, e.g.
# squeeze=bounded,squeeze_max_joint_delta=0.3; the default grid when none.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/squeeze_sweep}
settings=("${@:2}")
if [ ${#settings[@]} -eq 0 ]; then
  settings=(squeeze=least-norm squeeze=bounded,squeeze_max_joint_delta=0.000001)
  for cap in 0.1 0.2 0.3 0.5; do
    for damping in 0.01 0.1 1; do
      settings+=("squeeze=bounded,squeeze_max_joint_delta=$cap,squeeze_damping=$damping")
    done
  done
  for depth in 0.005 0.02; do
    settings+=("squeeze=bounded,squeeze_max_joint_delta=0.3,squeeze_damping=0.1,squeeze_depth=$depth")
  done
  for force in 0.5 1 2 5; do settings+=("squeeze=force,squeeze_force=$force,squeeze_max_joint_delta=0.3"); done
fi
bash "$root/scripts/build.sh" gdbench >&2
gdbench=$root/build/bin/gdbench
suite=$root/benchmarks/dexgraspnet_sample.yaml
mkdir -p "$out"
for setting in "${settings[@]}"; do
  overrides=(protocol=dexgraspnet benchmarks.0.grasps_per_object=60)
  IFS=, read -ra pairs <<< "$setting"
  for pair in "${pairs[@]}"; do overrides+=("protocol.$pair"); done
  dir="$out/$(echo "$setting" | tr ',=' '_-')"
  rm -rf "$dir"
  echo "squeeze_sweep: $setting" >&2
  "$root/build/bin/gdbench" run "$suite" --out "$dir" --threads "${GD_JOBS:-2}" --no-progress \
    "${overrides[@]}" > "$dir.log" 2>&1 || { echo "failed: see $dir.log" >&2; exit 1; }
  echo "$setting" > "$dir.setting"
done
/usr/bin/python3 - "$out" "${settings[@]}" <<'EOF'
import json, sqlite3, sys

out, settings = sys.argv[1], sys.argv[2:]

def load(setting):
    path = f"{out}/{setting.replace(',', '_').replace('=', '-')}/results.sqlite"
    rows = sqlite3.connect(path).execute(
        "select variant, object, grasp_index, status, details from trials")
    return {(r[0], r[1], r[2]): (r[3], json.loads(r[4] or "{}")) for r in rows}

def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))] if values else float("nan")

base = load("squeeze=least-norm")
print("| setting | released held | palm 3 cm back held | largest change p50 / p95 (rad) | flips vs least-norm (to held / to failed) |")
print("| :--- | ---: | ---: | ---: | ---: |")
for setting in settings:
    run = load(setting)
    released = [k for k in run if k[0] != "palm-3cm-back"]
    back = [k for k in run if k[0] == "palm-3cm-back"]
    held = lambda keys: sum(run[k][0] == "success" for k in keys)
    largest = [max(map(abs, run[k][1].get("squeeze_delta") or [0])) for k in released
               if "squeeze_delta" in run[k][1]]
    up = sum(run[k][0] == "success" and base[k][0] != "success" for k in released if k in base)
    down = sum(run[k][0] != "success" and base[k][0] == "success" for k in released if k in base)
    print(f"| {setting} | {held(released)}/{len(released)} ({100 * held(released) / len(released):.1f} %) "
          f"| {held(back)}/{len(back)} ({100 * held(back) / len(back):.1f} %) "
          f"| {percentile(largest, 0.5):.3f} / {percentile(largest, 0.95):.3f} | {up} / {down} |")
EOF
