# yaml-language-server: $schema=../../schemas/scene/v1.json
# The bundled work cells with their parts assembled (the final states of the bundled task
# models), for deriving contacts and tasks from geometry.  Millimetres, z up.
schema_version: 1
kind: scene
entries:
  - id: peg_assembled
    title: The round peg 15 mm into its hole
    objects:
      - {id: table, role: fixture, shape: {type: box, size_mm: [600, 600, 20]},
         pose: {position_mm: [0, 0, -70]}}
      - {id: hole_block, role: part,
         shape: {type: annulus, inner_radius_mm: 5.05, outer_radius_mm: 40, height_mm: 60},
         pose: {position_mm: [0, 0, -30]}}
      - {id: peg, role: part, shape: {type: cylinder, radius_mm: 5, height_mm: 40},
         pose: {position_mm: [0, 0, 5]}}
      - {id: gripper, role: robot, shape: {type: box, size_mm: [20, 30, 40]},
         pose: {position_mm: [0, 0, 45]}}
      - {id: second_robot, role: robot, shape: {type: box, size_mm: [150, 150, 400]},
         pose: {position_mm: [-250, 0, 130]}}
  - id: block_assembled
    title: The 20 mm block halfway into the rectangular hole
    objects:
      - {id: table, role: fixture, shape: {type: box, size_mm: [600, 600, 20]},
         pose: {position_mm: [0, 0, -70]}}
      - {id: hole_block, role: part,
         shape: {type: frame, size_mm: [100, 100, 60], opening_mm: [20.2, 20.2]},
         pose: {position_mm: [0, 0, -30]}}
      - {id: block, role: part, shape: {type: box, size_mm: [20, 20, 20]},
         pose: {position_mm: [0, 0, 0]}}
      - {id: gripper, role: robot, shape: {type: box, size_mm: [30, 40, 40]},
         pose: {position_mm: [0, 0, 30]}}
  - id: wall_assembled
    title: The block slid down the wall halfway into the hole beside it
    objects:
      - {id: table, role: fixture, shape: {type: box, size_mm: [600, 600, 20]},
         pose: {position_mm: [0, 0, -70]}}
      - {id: hole_block, role: part,
         shape: {type: frame, size_mm: [100, 100, 60], opening_mm: [20.2, 20.2]},
         pose: {position_mm: [0, 0, -30]}}
      - {id: wall, role: fixture, shape: {type: box, size_mm: [10, 100, 80]},
         pose: {position_mm: [15, 0, 40]}}
      - {id: block, role: part, shape: {type: box, size_mm: [20, 20, 20]},
         pose: {position_mm: [0, 0, 0]}}
  - id: slot_assembled
    title: The block between two walls
    objects:
      - {id: right_wall, role: fixture, shape: {type: box, size_mm: [10, 60, 60]},
         pose: {position_mm: [15, 0, 0]}}
      - {id: left_wall, role: fixture, shape: {type: box, size_mm: [10, 60, 60]},
         pose: {position_mm: [-15, 0, 0]}}
      - {id: block, role: part, shape: {type: box, size_mm: [20, 20, 20]},
         pose: {position_mm: [0, 0, 0]}}
  - id: screwdriver_assembled
    title: The 6 mm blade 2 mm into the 1.2 mm slot of a bolt head
    objects:
      - {id: plate, role: fixture, shape: {type: box, size_mm: [400, 400, 10]},
         pose: {position_mm: [0, 0, -9]}}
      - {id: bolt, role: part, shape: {type: frame, size_mm: [12, 12, 4], opening_mm: [12, 1.2]},
         pose: {position_mm: [0, 0, -2]}}
      - {id: blade, role: part, shape: {type: box, size_mm: [6, 1, 20]},
         pose: {position_mm: [0, 0, 8]}}
  - id: bayonet_assembled
    title: The pinned shaft turned, its pin in the groove of a housing stacked from rings
    objects:
      - {id: housing_low, role: part,
         shape: {type: annulus, inner_radius_mm: 6, outer_radius_mm: 40, height_mm: 9},
         pose: {position_mm: [0, 0, -15.5]}}
      - {id: groove, role: part,
         shape: {type: annulus, inner_radius_mm: 10.5, outer_radius_mm: 40, height_mm: 2},
         pose: {position_mm: [0, 0, -10]}}
      - {id: housing_high, role: part,
         shape: {type: annulus, inner_radius_mm: 6, outer_radius_mm: 40, height_mm: 9},
         pose: {position_mm: [0, 0, -4.5]}}
      - {id: shaft, role: part, shape: {type: cylinder, radius_mm: 6, height_mm: 60},
         pose: {position_mm: [0, 0, 10]}}
      - {id: pin, role: part, shape: {type: box, size_mm: [4, 2, 2]},
         pose: {position_mm: [8, 0, -10]}}
