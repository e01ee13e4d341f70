# graspdreamer on a real human demonstration: the DexMV mustard-bottle
# recording (../shared/data/real_demos/dexmv_mustard), imported into
# ../../out/dexmv with `gdbench demo import-dexmv` (docs/demonstrations.md),
# against the YCB mustard bottle's convex pieces, with Allegro and Shadow.
# The recording has no depth: registration goes through its object pose
# estimates and the benchmark's object pose (an oracle, named in the variant).
# Only the bottle's "pick up" task has a demonstration; its other tasks'
# trials fail for want of one, and are shown.
suite: dexmv-mustard
benchmarks:
  - name: objects
    root: ../../../shared/data/real_objects
    annotations: ../annotations/real_objects
    split: real
    objects: [ycb/006_mustard_bottle]
hands: [allegro, shadow]
methods:
  - {name: graspdreamer, demos: "folder:../../out/dexmv", pipeline: {registration: object_poses}}
protocol: dexgraspnet
