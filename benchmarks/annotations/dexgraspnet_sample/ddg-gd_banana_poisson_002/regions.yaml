# The banana lies along x; its stem is the thin end beyond x = -0.54 (piece 3).
schema: 1
frame: object
default: body
parts:
  - label: stem
    regions:
      - halfspace: {normal: [-1, 0, 0], offset: 0.54}
