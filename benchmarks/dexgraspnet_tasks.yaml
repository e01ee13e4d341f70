# The paper's Table II in shape, on the three DexGraspNet sample objects in
# ../shared/data: each object's tasks (tasks.json and parts.json kept in
# benchmarks/annotations/dexgraspnet_sample, labelled by regions.yaml there),
# planned by graspdreamer on synthetic demonstrations and by the mesh
# heuristic, with Allegro and Shadow, tested under the dexgraspnet protocol.
suite: dexgraspnet-tasks
seeds: 3
benchmarks:
  - name: dexgraspnet
    root: ../../shared/data/dexgraspnet_sample
    annotations: annotations/dexgraspnet_sample
    split: sample
hands: [allegro, shadow]
methods:
  - {name: graspdreamer, demos: "synthetic:clean"}
  - heuristic-palm-facing
protocol: dexgraspnet
