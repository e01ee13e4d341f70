# The jaws meet at -y (a piece bridges them at the tip); the handles open
# apart at +y; the spring and pivot lie between (from the pieces' bounds).
schema: 1
default: pivot
parts:
  - label: handle
    regions:
      - box: {min: [-1, 0.009, -1], max: [1, 1, 1]}
  - label: jaw
    regions:
      - box: {min: [-1, -1, -1], max: [1, -0.029, 1]}
