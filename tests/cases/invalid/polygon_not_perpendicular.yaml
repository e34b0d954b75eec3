schema_version: 1
kind: contact-configuration
contacts:
  - normal: [0, 0, 1]
    polygon: [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.25]]
