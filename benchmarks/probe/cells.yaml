# The probe of 2026-12-25 outside the calibration study's design (docs/calibration.md):
# a mesh peg and plate, and a 24-tooth gear pair.
schema_version: 1
kind: scene
entries:
  - id: nu_mesh_cell
    title: A chamfered mesh peg above a mesh plate
    objects:
      - {id: table, role: fixture, shape: {type: box, size_mm: [400, 400, 20]},
         pose: {position_mm: [0, 0, -30]}}
      - {id: plate, role: part, shape: {type: mesh, path: plate.obj},
         pose: {position_mm: [0, 0, -10]}}
      - {id: peg, role: part, shape: {type: mesh, path: peg.stl},
         pose: {position_mm: [0, 0, 18]}}
      - {id: gripper, role: robot, shape: {type: box, size_mm: [16, 24, 30]},
         pose: {position_mm: [0, 0, 48]}}
  - id: nu_gear_cell
    title: A 24-tooth module-1.5 gear onto a 30-tooth fixed gear
    objects:
      - {id: base, role: fixture, shape: {type: box, size_mm: [300, 200, 20]},
         pose: {position_mm: [20, 0, -40]}}
      - {id: fixed_gear, role: part,
         shape: {type: gear, teeth: 30, module_mm: 1.5, height_mm: 10},
         pose: {position_mm: [40.5, 0, -25]}}
      - {id: gear, role: part,
         shape: {type: gear, teeth: 24, module_mm: 1.5, height_mm: 10, bore_radius_mm: 4},
         pose: {position_mm: [0, 0, -13]}}
      - {id: shaft, role: fixture, shape: {type: cylinder, radius_mm: 4, height_mm: 60},
         pose: {position_mm: [0, 0, 0]}}
