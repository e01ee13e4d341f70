# Post-grasp manipulation (the seed paper's Table IV tasks and its
# policy-learning tasks): pull a tissue from its box, open a pot, take a
# flower from a vase, pick up a bottle; built in memory (benchmarks/mini/),
# scored per stage by the "postgrasp" protocol (docs/manipulation.md).
# graspdreamer follows synthetic demonstrations whose object moves along the
# task's motion after the grasp ("clean"), and ones whose motion turns,
# a third of the way along, down through what holds the object
# ("implausible-motion": the long-horizon hallucination of generated video).
suite: manipulation
benchmarks:
  - {name: manipulation, split: manipulation}
hands: [allegro, shadow, robotiq-2f85]
methods:
  - {name: graspdreamer, demos: "synthetic:clean"}
  - {name: graspdreamer, demos: "synthetic:implausible-motion"}
protocol: postgrasp
