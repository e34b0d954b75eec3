schema_version: 1
kind: contact-configuration
rotation_axis: [0, 0, 0]
contacts: []
