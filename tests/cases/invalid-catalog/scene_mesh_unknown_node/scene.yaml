schema_version: 1
kind: scene
entries:
  - id: glb_cell
    objects:
      - {id: wall, role: fixture, shape: {type: mesh, path: cell.glb, node: wall}, pose: {position_mm: [0, 0, 0]}}
      - {id: block, role: part, shape: {type: mesh, path: cell.glb, node: blok}, pose: {position_mm: [0, 0, 12]}}
