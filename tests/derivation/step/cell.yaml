# yaml-language-server: $schema=../../../schemas/scene/v1.json
# A round peg 15 mm into a hole through a block, both parts STEP files (written by gmsh's
# OpenCASCADE kernel, in millimetres, in the assembled frame).
schema_version: 1
kind: scene
entries:
  - id: step_cell
    title: The round peg in its hole, from STEP files
    objects:
      - {id: block, role: part, shape: {type: mesh, path: hole.step}, pose: {position_mm: [0, 0, 0]}}
      - {id: peg, role: part, shape: {type: mesh, path: peg.step}, pose: {position_mm: [0, 0, 0]}}
