schema_version: 1
kind: contact-configuration
contacts:
  - {point: [1, 0, 0], normal: [-0.6, -0.8, 0]}
  - {point: [-1, 0, 0], normal: [3, 4, 0]}
