schema_version: 1
kind: scene
entries:
  - id: twice
    objects:
      - {id: block, role: part, shape: {type: box, size_mm: [10, 10, 10]}, pose: {position_mm: [0, 0, 0]}}
      - {id: block, role: part, shape: {type: box, size_mm: [10, 10, 10]}, pose: {position_mm: [20, 0, 0]}}
