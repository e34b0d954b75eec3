schema_version: 1
kind: contact-configuration
contacts:
  - cylinder:
      axis_point: [0, 0, 0]
      axis: [0, 0, 1]
      radius: 2
      contact: half
      towards: [0, 0, -1]
