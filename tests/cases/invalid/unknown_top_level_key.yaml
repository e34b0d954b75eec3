schema_version: 1
kind: contact-configuration
rotation_axes: [0, 0, 1]
contacts: []
