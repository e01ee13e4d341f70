# The embedded mini suite: seven everyday objects with named functional parts,
# generated in memory (no files needed), one trial per (object, task, hand).
suite: mini
benchmarks:
  - name: mini
    split: mini
hands: [allegro, shadow, robotiq-2f85]
methods: [heuristic-palm-facing]
protocol: dexgraspnet
