# The embedded mini suite: seven everyday objects with named functional parts,
# generated in memory (no files needed), one trial per (object, task, hand).
# The mini-taskgrasp rows run the same objects as a TaskGrasp tree (clouds,
# 25 candidates each, task labels, t/o fold-0 splits), written into the run
# folder under inputs/; the 2F-85's grasps are also lifted and shaken.
# graspdreamer runs the seed paper's pipeline on a synthetic demonstration
# of each (object, task) (benchmarks/synthetic/, profile "clean"); the
# heuristic and random-candidate are the baselines beside it.
suite: mini
benchmarks:
  - name: mini
    split: mini
  - name: mini-taskgrasp
    split: t/0
    hands: [robotiq-2f85]
    protocol: jaw-lift-shake
  - name: mini-taskgrasp
    split: o/0
    hands: [robotiq-2f85]
    protocol: jaw-lift-shake
hands: [allegro, shadow, robotiq-2f85]
methods:
  - heuristic-palm-facing
  - random-candidate
  - {name: graspdreamer, demos: "synthetic:clean"}
protocol: dexgraspnet
