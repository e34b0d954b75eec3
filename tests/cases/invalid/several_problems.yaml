schema_version: 1
kind: contact-configuration
reference_point: [0, 0]
contacts:
  - point: [0, 0, 0]
    normal: [0, 0, 0]
  - normal: [0, 0, 1]
    polygon: [[0, 0, 0], [0, 0, 0], [1, 1, 0]]
  - point: [0, 0, 0]
    normal: [1, 0, 0]
    colour: red
