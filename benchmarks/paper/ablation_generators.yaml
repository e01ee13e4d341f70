# The seed paper's generator ablation in shape: the full pipeline fed by
# different demonstration sources. Without the video models here, the
# sources are the synthetic generator's profiles, each reproducing one
# generator/estimator failure (docs/demonstrations.md); a real generator's
# bundles enter as demos: "folder:PATH" (or "providers:FILE"). Tables: gdbench report D --layout generators
suite: paper-ablation-generators
seeds: 2
benchmarks:
  - {name: mini, split: mini}
hands: [allegro, shadow, robotiq-2f85]
methods:
  - {name: graspdreamer, demos: "synthetic:clean"}
  - {name: graspdreamer, demos: "synthetic:generator-drift"}
  - {name: graspdreamer, demos: "synthetic:video-depth"}
  - {name: graspdreamer, demos: "synthetic:hand-estimator"}
  - {name: graspdreamer, demos: "synthetic:segmentation"}
protocol: dexgraspnet
