# The handle is on +x: the pieces wholly at x >= 0.042 m with |y| <= 0.01 m
# (../shared/data/real_objects/README.md); everything else is the body.
schema: 1
default: body
parts:
  - label: handle
    regions:
      - box: {min: [0.042, -0.01, -1], max: [1, 0.01, 1]}
