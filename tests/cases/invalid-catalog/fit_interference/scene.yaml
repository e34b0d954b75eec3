schema_version: 1
kind: scene
entries:
  - id: fit_interference_cell
    objects:
      - {id: hole_block, role: part,
         shape: {type: annulus, inner_radius_mm: 4.98, outer_radius_mm: 40, height_mm: 60},
         pose: {position_mm: [0, 0, -30]}}
      - {id: peg, role: part, shape: {type: cylinder, radius_mm: 5, height_mm: 40},
         pose: {position_mm: [0, 0, 25]}}
