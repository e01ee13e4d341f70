# The seed paper's Table II in shape: methods per hand (Allegro, Shadow) x
# category groups x {Success, PIA, Intent}, on the DexGraspNet sample's
# annotated objects and the shared real objects (../shared/data/real_objects,
# annotated in benchmarks/annotations/real_objects), one run.
# The imported row is another method's grasps from a JSONL file (methods.2.file);
# scripts/paper_tables.sh makes one with `gdbench export-plans` from a
# heuristic run (no other method's outputs exist for these objects), so that
# row re-scores the heuristic's exported grasps through the import path.
# A user's DexGraspNet root: benchmarks.0.root=/data/dexgraspnet.
# Tables: gdbench report D --layout dex --format tex
suite: paper-table2
benchmarks:
  - name: dexgraspnet
    root: ../../../shared/data/dexgraspnet_sample
    annotations: ../annotations/dexgraspnet_sample
    split: sample
  - name: objects
    root: ../../../shared/data/real_objects
    annotations: ../annotations/real_objects
    split: real
hands: [allegro, shadow]
methods:
  - {name: graspdreamer, demos: "synthetic:clean"}
  - heuristic-palm-facing
  - {name: imported, file: ../../out/paper/heuristic-plans.jsonl, variant: heuristic-export}
protocol: dexgraspnet
categories:
  Kitchenware: [core-mug-*, sem-Bottle-*, mujoco_mug, "ycb/025_mug/*", ycb/006_mustard_bottle]
  Mechanic tool: ["workshop_tools/*", ycb/051_large_clamp]
