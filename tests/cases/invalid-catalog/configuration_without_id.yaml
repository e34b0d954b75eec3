schema_version: 1
kind: contact-configuration
contacts: []
