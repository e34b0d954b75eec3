schema_version: 1
kind: scene
entries:
  - id: typo_cell
    objects:
      - {id: b, role: part, shape: {type: box, sise_mm: [1, 1, 1]}, pose: {position_mm: [0, 0, 0]}}
