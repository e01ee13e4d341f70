# The seed paper's Table I in shape: methods x {object generalization o/0,
# task generalization t/0} x {Success, PIA, Intent}, with the parallel jaw.
# mini-taskgrasp stands in for a TaskGrasp root here; with the real release:
#   gdbench run benchmarks/paper/table1_taskgrasp.yaml --out D \
#     benchmarks.0.name=taskgrasp benchmarks.0.root=/data/taskgrasp \
#     benchmarks.1.name=taskgrasp benchmarks.1.root=/data/taskgrasp
# then: gdbench report D --layout taskgrasp --format tex
suite: paper-table1
benchmarks:
  - {name: mini-taskgrasp, split: o/0}
  - {name: mini-taskgrasp, split: t/0}
hands: [robotiq-2f85]
methods:
  - {name: graspdreamer, demos: "synthetic:clean"}
  - heuristic-palm-facing
  - random-candidate
protocol: jaw-lift-shake
