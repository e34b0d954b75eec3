# yaml-language-server: $schema=../../schemas/scene/v1.json
# Work cells of the bundled examples, in millimetres; the task frame's origin is at the
# mating point, z up.  The second robot of each cell is an obstacle the sensor must avoid.
# Holes are modelled (annulus, frame) so that a simulated range finder sees their rims.
schema_version: 1
kind: scene
entries:
  - id: peg_cell
    title: Round peg above a hole in a fixture block
    objects:
      - {id: table, role: fixture, shape: {type: box, size_mm: [600, 600, 20]},
         pose: {position_mm: [0, 0, -70]}}
      - {id: hole_block, role: part,
         shape: {type: annulus, inner_radius_mm: 5.05, outer_radius_mm: 40, height_mm: 60},
         pose: {position_mm: [0, 0, -30]}}
      - {id: peg, role: part, shape: {type: cylinder, radius_mm: 5, height_mm: 40},
         pose: {position_mm: [0, 0, 25]}}
      - {id: gripper, role: robot, shape: {type: box, size_mm: [20, 30, 40]},
         pose: {position_mm: [0, 0, 60]}}
      - {id: second_robot, role: robot, shape: {type: box, size_mm: [150, 150, 400]},
         pose: {position_mm: [-250, 0, 130]}}
  - id: screwdriver_cell
    title: Screwdriver above a bolt on a plate
    objects:
      - {id: plate, role: fixture, shape: {type: box, size_mm: [400, 400, 10]},
         pose: {position_mm: [0, 0, -15]}}
      - {id: bolt, role: part, shape: {type: frame, size_mm: [12, 12, 4], opening_mm: [12, 1.2]},
         pose: {position_mm: [0, 0, -2]}}
      - {id: screwdriver, role: part, shape: {type: cylinder, radius_mm: 3, height_mm: 120},
         pose: {position_mm: [0, 0, 65]}}
      - {id: nut_runner_robot, role: robot, shape: {type: box, size_mm: [120, 120, 300]},
         pose: {position_mm: [0, -220, 140]}}
  - id: gear_cell
    title: A gear on its shaft above a fixed gear
    objects:
      - {id: base, role: fixture, shape: {type: box, size_mm: [300, 200, 20]},
         pose: {position_mm: [20, 0, -40]}}
      - {id: fixed_gear, role: part,
         shape: {type: gear, teeth: 40, module_mm: 1, height_mm: 10},
         pose: {position_mm: [40, 0, -25]}}
      - {id: gear, role: part,
         shape: {type: gear, teeth: 40, module_mm: 1, height_mm: 10, bore_radius_mm: 4},
         pose: {position_mm: [0, 0, -13]}}
      - {id: shaft, role: fixture, shape: {type: cylinder, radius_mm: 4, height_mm: 60},
         pose: {position_mm: [0, 0, 0]}}
  - id: block_cell
    title: A 20 mm block above a rectangular hole in a fixture
    objects:
      - {id: table, role: fixture, shape: {type: box, size_mm: [600, 600, 20]},
         pose: {position_mm: [0, 0, -70]}}
      - {id: hole_block, role: part,
         shape: {type: frame, size_mm: [100, 100, 60], opening_mm: [20.2, 20.2]},
         pose: {position_mm: [0, 0, -30]}}
      - {id: block, role: part, shape: {type: box, size_mm: [20, 20, 20]},
         pose: {position_mm: [0, 0, 12]}}
      - {id: gripper, role: robot, shape: {type: box, size_mm: [30, 40, 40]},
         pose: {position_mm: [0, 0, 42]}}
      - {id: second_robot, role: robot, shape: {type: box, size_mm: [150, 150, 400]},
         pose: {position_mm: [250, 250, 130]}}
  - id: wall_cell
    title: A 20 mm block held against a wall beside a rectangular hole
    objects:
      - {id: table, role: fixture, shape: {type: box, size_mm: [600, 600, 20]},
         pose: {position_mm: [0, 0, -70]}}
      - {id: hole_block, role: part,
         shape: {type: frame, size_mm: [100, 100, 60], opening_mm: [20.2, 20.2]},
         pose: {position_mm: [0, 0, -30]}}
      - {id: wall, role: fixture, shape: {type: box, size_mm: [10, 100, 80]},
         pose: {position_mm: [15, 0, 40]}}
      - {id: block, role: part, shape: {type: box, size_mm: [20, 20, 20]},
         pose: {position_mm: [0, 0, 12]}}
      - {id: gripper, role: robot, shape: {type: box, size_mm: [30, 40, 40]},
         pose: {position_mm: [0, 0, 42]}}
  - id: bayonet_cell
    title: A pinned shaft in its housing, the pin in the axial slot above the groove
    objects:
      - {id: housing, role: part, shape: {type: box, size_mm: [80, 80, 40]},
         pose: {position_mm: [0, 0, -20]}}
      - {id: shaft, role: part, shape: {type: cylinder, radius_mm: 6, height_mm: 60},
         pose: {position_mm: [0, 0, 10]}}
      - {id: pin, role: part, shape: {type: box, size_mm: [4, 2, 2]},
         pose: {position_mm: [8, 0, 5]}}
      - {id: gripper, role: robot, shape: {type: box, size_mm: [30, 30, 30]},
         pose: {position_mm: [0, 0, 55]}}
