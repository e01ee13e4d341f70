# The seed paper's component ablation ("w/o hand opt", "w/o taxonomy",
# "w/o contact") on the mini suite, each variant paired with the full
# pipeline trial by trial (the run prints the paired table). Tables:
# gdbench report D --layout ablation --format tex
suite: paper-ablation-components
seeds: 2
benchmarks:
  - {name: mini, split: mini}
hands: [allegro, shadow, robotiq-2f85]
methods:
  - {name: graspdreamer, demos: "synthetic:clean"}
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {hand_opt: false}}
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {taxonomy: false}}
  - {name: graspdreamer, demos: "synthetic:clean", pipeline: {contact: false}}
protocol: dexgraspnet
