schema_version: 1
kind: contact-configuration
contacts: []
---
schema_version: 1
kind: contact-configuration
contacts: []
