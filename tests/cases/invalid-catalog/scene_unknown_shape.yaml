schema_version: 1
kind: scene
entries:
  - id: with_sphere
    objects:
      - {id: ball, role: part, shape: {type: sphere, radius_mm: 3}, pose: {position_mm: [0, 0, 0]}}
