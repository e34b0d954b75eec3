schema_version: 1
kind: sensors
entries: []
