schema_version: 1
kind: scene
entries:
  - id: scene_mesh_in_metres_cell
    objects:
      - {id: hole_block, role: part,
         shape: {type: annulus, inner_radius_mm: 4.05, outer_radius_mm: 40, height_mm: 60},
         pose: {position_mm: [0, 0, -30]}}
      - {id: peg, role: part, shape: {type: mesh, path: peg.stl},
         pose: {position_mm: [0, 0, 25]}}
