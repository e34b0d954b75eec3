schema_version: 1
kind: contact-configuration
contacts:
  - point: [0, 0, 0
    normal: [0, 0, 1]
