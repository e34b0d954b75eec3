schema_version: 1
kind: scene
entries:
  - id: with_step
    objects:
      - {id: robot, role: robot, shape: {type: mesh, path: robot.dxf}, pose: {position_mm: [0, 0, 0]}}
