schema_version: 1
kind: sensing-primitive
entries:
  - id: circle_on_edge_sensor
    feature: circular_edge
    sensors: [edge_sensor]
    measures: centre_in_plane
