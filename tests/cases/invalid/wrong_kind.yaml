schema_version: 1
kind: contact-configurations
contacts: []
