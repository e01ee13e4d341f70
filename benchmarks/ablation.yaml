# The seed paper's ablation (its "w/o hand opt", "w/o taxonomy", "w/o contact")
# on the mini suite, swept over synthetic demonstration profiles: each
# variant against the full pipeline, trial by trial (same object, task, hand,
# demonstration). `gdbench run` prints the summary, then the paired table
# (also DIR/tables/ablation.md): discordant pairs and an exact McNemar p.
# Rows name the variant in `variant` (full, hand_opt=off, ...; the oracle
# variants object_geometry=mesh and part_source=oracle read the benchmark's
# mesh and part labels) and the demonstrations in `demos` (the profile).
suite: ablation
seeds: 2
benchmarks:
  - name: mini
    split: mini
hands: [allegro, shadow, robotiq-2f85]
methods:
  - {name: graspdreamer, demos: "synthetic:clean"}
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {hand_opt: false}}
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {taxonomy: false}}
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {contact: false}}
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {object_geometry: mesh}}
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {part_source: oracle}}
  - {name: graspdreamer, demos: "synthetic:scale-drift"}
  - {name: graspdreamer, demos: "synthetic:scale-drift", pipeline: {hand_opt: false}}
  - {name: graspdreamer, demos: "synthetic:scale-drift", pipeline: {contact: false}}
  - {name: graspdreamer, demos: "synthetic:depth-affine"}
  - {name: graspdreamer, demos: "synthetic:depth-affine", pipeline: {hand_opt: false}}
  - {name: graspdreamer, demos: "synthetic:depth-affine", pipeline: {contact: false}}
  - {name: graspdreamer, demos: "synthetic:generator-drift"}
  - {name: graspdreamer, demos: "synthetic:generator-drift", pipeline: {hand_opt: false}}
  - {name: graspdreamer, demos: "synthetic:generator-drift", pipeline: {contact: false}}
  - {name: graspdreamer, demos: "synthetic:generator-drift", pipeline: {object_geometry: mesh}}
  - {name: graspdreamer, demos: "synthetic:generator-drift", pipeline: {part_source: oracle}}
  - {name: graspdreamer, demos: "synthetic:video-depth"}
  - {name: graspdreamer, demos: "synthetic:video-depth", pipeline: {hand_opt: false}}
  - {name: graspdreamer, demos: "synthetic:video-depth", pipeline: {contact: false}}
  - {name: graspdreamer, demos: "synthetic:hand-estimator"}
  - {name: graspdreamer, demos: "synthetic:hand-estimator", pipeline: {hand_opt: false}}
  - {name: graspdreamer, demos: "synthetic:hand-estimator", pipeline: {contact: false}}
  - {name: graspdreamer, demos: "synthetic:segmentation"}
  - {name: graspdreamer, demos: "synthetic:segmentation", pipeline: {hand_opt: false}}
  - {name: graspdreamer, demos: "synthetic:segmentation", pipeline: {contact: false}}
protocol: dexgraspnet
