schema_version: 1
kind: contact-configuration
contacts:
  - &floor {point: [1, 1, 0], normal: [0, 0, 1]}
  - *floor
  - {point: [-1, -1, 0], normal: [0, 0, 1]}
