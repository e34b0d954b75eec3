schema_version: 2
kind: contact-configuration
contacts: []
