schema_version: 1
kind: scene
entries:
  - id: with_broken_mesh
    objects:
      - {id: robot, role: robot, shape: {type: mesh, path: robot.stl}, pose: {position_mm: [0, 0, 0]}}
