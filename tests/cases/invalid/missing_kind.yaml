schema_version: 1
contacts: []
