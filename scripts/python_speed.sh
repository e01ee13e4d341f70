#!/usr/bin/env bash
# The Python module's cost against the command line, on the same grasps: the
# DexGraspNet sample's released grasps (GRASPS per object, 3 objects, the
# DexGraspNet Shadow hand, protocol dexgraspnet) through `gdbench eval`
# (whole process: start, hand and scene compile, trials, store), then through
# gdbench.evaluate from Python (scene compile and the batch), both on one
# thread; then each object's batch evaluated twice by Scene.evaluate
# (threads=1), one call after the other in one Python thread against two
# Python threads at once (the GIL released: the ratio nears 2 on 2 cores). Timings on a shared or
# virtual machine drift: compare figures of one invocation only.
#
#   bash scripts/python_speed.sh [GRASPS]     (default 24)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
grasps=${1:-24}
bash "$root/scripts/build.sh" gdbench gdbench_python
export PYTHONPATH=$root/build/python
/usr/bin/python3 - "$root" "$grasps" <<'PY'
import os, subprocess, sys, tempfile, threading, time
import numpy as np
import gdbench

root, grasps = sys.argv[1], int(sys.argv[2])
shared = os.path.join(root, "../shared/data")
sample = os.path.join(shared, "dexgraspnet_sample")
hand_dir = os.path.join(shared, "hands/dexgraspnet_shadow")
xml, meshes = os.path.join(hand_dir, "shadow_hand_wrist_free.xml"), os.path.join(hand_dir, "meshes")
gdbench_bin = os.path.join(root, "build/bin/gdbench")
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "eval")
    start = time.perf_counter()
    subprocess.run([gdbench_bin, "eval", "--benchmark", "dexgraspnet", "--root", sample, "--hand", xml,
                    "--asset-root", meshes, "--grasps-per-object", str(grasps), "--protocol",
                    "dexgraspnet", "--out", out, "--no-progress", "--threads", "1"],
                   check=True, stdout=subprocess.DEVNULL)
    cli = time.perf_counter() - start
    trials = gdbench.Run(out).trials()
hand = gdbench.Hand(xml, asset_root=meshes)
groups = {}
for t in trials:
    groups.setdefault((t["object"], t["details"]["scale"]), []).append(t)
batches = []
for (code, scale), group in sorted(groups.items()):
    poses = np.array([t["details"]["grasp_W"]["pose"] for t in group])
    joints = np.array([[t["details"]["grasp_W"]["joints"][n] for n in hand.joint_names] for t in group])
    batches.append((gdbench.Object(os.path.join(sample, "meshdata", code), scale=scale), poses, joints, group))
start = time.perf_counter()
agree = 0
scenes = []
for obj, poses, joints, group in batches:
    scene = gdbench.Scene(hand, obj)
    scenes.append(scene)
    result = scene.evaluate(poses, joints, threads=1)
    agree += sum(bool(s) == (t["status"] == "success") for s, t in zip(result["success"], group))
python = time.perf_counter() - start
print(f"{len(trials)} grasps: gdbench eval {cli:.2f} s, gdbench.evaluate {python:.2f} s "
      f"(CLI / Python {cli / python:.2f}); verdicts agree on {agree} of {len(trials)}")

# The same batch twice (equal work): one after the other in one Python
# thread, then at once in two.
start = time.perf_counter()
for scene, (obj, poses, joints, group) in zip(scenes, batches):
    scene.evaluate(poses, joints, threads=1)
    scene.evaluate(poses, joints, threads=1)
one = time.perf_counter() - start
start = time.perf_counter()
for scene, (obj, poses, joints, group) in zip(scenes, batches):
    threads = [threading.Thread(target=scene.evaluate, args=(poses, joints, 1)) for _ in range(2)]
    for t in threads: t.start()
    for t in threads: t.join()
two = time.perf_counter() - start
print(f"each batch twice: one Python thread {one:.2f} s, two Python threads at once {two:.2f} s "
      f"(ratio {one / two:.2f})")
PY
