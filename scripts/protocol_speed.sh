#!/usr/bin/env bash
# The success protocol's speed-ups, measured on the DexGraspNet sample
# (benchmarks/dexgraspnet_sample.yaml: 699 released grasps and the same with
# the palm 3 cm back, 1,398 trials; needs ../shared/data). The preset runs
# with every speed-up off (protocol.stop_when_decided=false: each test to
# its full length, the closing to its end) and as the preset is, one after
# the other, twice (off, on, off, on), on GD_JOBS threads (2). Prints
# core-milliseconds per trial and grasps per second per core of each (the
# trials' own timings, the two passes summed), their ratio, and how many
# verdicts agree, over all trials and over those either run held, flips
# counted both ways. Timings on a shared or virtual machine drift: compare
# only figures from one invocation.
#
#   bash scripts/protocol_speed.sh [PRESET [OUT [KEY=VALUE...]]]
# PRESET: dexgraspnet (default), dexgraspbench, ...; KEY=VALUE: overrides
# for the run with the speed-ups on (e.g. protocol.settled_time=0.1), to
# measure a candidate before it joins the preset. GD_BASELINE_GDBENCH: a
# gdbench built from another revision for the runs with speed-ups off, so
# the ratio is new code over old.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
preset=${1:-dexgraspnet}
out=${2:-$root/out/protocol_speed/$preset}
overrides=("${@:3}")
bash "$root/scripts/build.sh" gdbench
gdbench=$root/build/bin/gdbench
baseline=${GD_BASELINE_GDBENCH:-$gdbench}
suite=$root/benchmarks/dexgraspnet_sample.yaml
threads=${GD_JOBS:-2}
rm -rf "$out"/off* "$out"/on*
mkdir -p "$out"
echo "protocol_speed: $preset, every speed-up off, then on, twice (a few minutes)" >&2
for pass in 1 2; do
  "$baseline" run "$suite" --out "$out/off$pass" --threads "$threads" --no-progress \
    "protocol=$preset" protocol.stop_when_decided=false > "$out/off$pass.log" 2>&1
  "$gdbench" run "$suite" --out "$out/on$pass" --threads "$threads" --no-progress \
    "protocol=$preset" "${overrides[@]}" > "$out/on$pass.log" 2>&1
done
/usr/bin/python3 - "$out" "$preset" <<'EOF'
import json, sqlite3, sys

def load(path):
    rows = sqlite3.connect(path).execute(
        "select method, variant, object, grasp_index, seed, status, timings from trials")
    return {r[:5]: (r[5], json.loads(r[6])) for r in rows}

out = sys.argv[1]
off, on = load(f"{out}/off1/results.sqlite"), load(f"{out}/on1/results.sqlite")
again = {"off": load(f"{out}/off2/results.sqlite"), "on": load(f"{out}/on2/results.sqlite")}
keys = sorted(off)
assert sorted(on) == keys, "the two runs hold different trials"
for name, run in again.items():
    first = off if name == "off" else on
    assert all(run[k][0] == first[k][0] for k in keys), f"the two passes of {name} differ in a verdict"
def total(run, field):
    second = again["off"] if run is off else again["on"]
    return sum(run[k][1].get(field, 0) + second[k][1].get(field, 0) for k in keys) / 2
held = lambda run, k: run[k][0] == "success"
lost = sum(held(off, k) and not held(on, k) for k in keys)
gained = sum(not held(off, k) and held(on, k) for k in keys)
either = sum(held(off, k) or held(on, k) for k in keys)
n = len(keys)
print(f"| {sys.argv[2]} | speed-ups off | on | on / off |")
print("| :--- | ---: | ---: | ---: |")
for label, field, scale in [("core-ms per trial", "total", 1e3 / n), ("steps per trial", "steps", 1 / n),
                            ("mj_step ms per trial", "mj_step", 1e3 / n)]:
    a, b = total(off, field) * scale, total(on, field) * scale
    print(f"| {label} | {a:.1f} | {b:.1f} | {b / a:.3f} |")
a, b = n / total(off, "total"), n / total(on, "total")
print(f"| grasps per second per core | {a:.2f} | {b:.2f} | **{b / a:.2f}x** |")
print(f"| held | {sum(held(off, k) for k in keys)} | {sum(held(on, k) for k in keys)} | |")
print(f"\nverdicts: {n - lost - gained} of {n} the same ({100 * (n - lost - gained) / n:.2f} %); "
      f"of the {either} held by either, {either - lost - gained} the same "
      f"({100 * (either - lost - gained) / max(either, 1):.1f} %); "
      f"held only with speed-ups off {lost}, only with them on {gained}")
EOF
