schema_version: 1
kind: sensing-primitive
entries:
  - id: edge_on_lrf2
    feature: straight_edge
    sensors: [lrf2]
    measures: perpendicular_in_plane
