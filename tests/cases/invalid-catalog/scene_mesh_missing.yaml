schema_version: 1
kind: scene
entries:
  - id: with_mesh
    objects:
      - {id: robot, role: robot, shape: {type: mesh, path: meshes/robot.stl}, pose: {position_mm: [0, 0, 0]}}
