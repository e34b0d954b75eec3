schema_version: 1
kind: contact-configuration
contacts:
  - cylinder: {axis_point: [-4, 0, 0], axis: [1, 0, 0], radius: 1, length: 8, contact: full}
