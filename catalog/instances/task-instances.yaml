# yaml-language-server: $schema=../../schemas/task-instance/v1.json
# Instantiated task models: the operations with real dimensions, as an assembly planner
# (or observation of a person) would give them.
schema_version: 1
kind: task-instance
entries:
  - id: peg_in_hole_r5
    title: A 10 mm round peg into a hole with 0.05 mm clearance per side
    task_model: insert_round_peg
    scene: peg_cell
    sensor: lrf
    bindings:
      - {slot: peg, object: peg}
      - {slot: hole, object: hole_block}
    dimensions: {radius_mm: 5, hole_radius_mm: 5.05, gripper_width_mm: 8, depth_mm: 15}
    clearance_mm: 0.05
    motion:
      grasp: [0, 0, 40]
      approach: [0, 0, 5]
      depart: [0, 0, 80]
    uncertainty: {object_position_sigma_mm: 0.08, robot_position_sigma_mm: 0.02}
  - id: screwdriver_on_m8_bolt
    title: A 6 mm screwdriver blade into the 1.2 mm slot of an M8 bolt head
    task_model: put_screwdriver_on_bolt
    scene: screwdriver_cell
    sensor: lrf
    bindings:
      - {slot: screwdriver, object: screwdriver}
      - {slot: bolt, object: bolt}
    dimensions: {bolt_head_radius_mm: 6, slot_width_mm: 1.2, blade_thickness_mm: 1.0}
    clearance_mm: 0.1
    motion:
      grasp: [0, 0, 100]
      approach: [0, 0, 3]
      depart: [0, 0, 60]
    uncertainty: {object_position_sigma_mm: 0.4, robot_position_sigma_mm: 0.05,
                  object_rotation_sigma_deg: 5}
  - id: gear_mating_m1
    title: A module-1, 40-tooth gear into mesh with 0.05 mm backlash per flank
    task_model: mate_gears
    scene: gear_cell
    sensor: lrf
    bindings:
      - {slot: gear, object: gear}
      - {slot: fixed_gear, object: fixed_gear}
    dimensions: {pitch_radius_mm: 20, module_mm: 1, teeth: 40,
                 gear_face_z_mm: -8, fixed_gear_face_z_mm: -20}
    clearance_mm: 0.05
    motion:
      grasp: [0, 0, 20]
      approach: [0, 0, 2]
      depart: [0, 0, 50]
    uncertainty: {object_position_sigma_mm: 0.02, robot_position_sigma_mm: 0.02,
                  object_rotation_sigma_deg: 1}
  - id: block_into_hole_w20
    title: A 20 mm block into a rectangular hole with 0.1 mm clearance per side (group a)
    task_model: insert_block_into_hole
    scene: block_cell
    sensor: lrf
    bindings:
      - {slot: block, object: block}
      - {slot: hole, object: hole_block}
    dimensions: {block_width_mm: 20, hole_width_mm: 20.2}
    clearance_mm: 0.1
    motion: {grasp: [0, 0, 22], approach: [0, 0, 3], depart: [0, 0, 80]}
    uncertainty: {object_position_sigma_mm: 0.12, robot_position_sigma_mm: 0.03,
                  object_rotation_sigma_deg: 1}
  - id: block_along_wall_w20
    title: A 20 mm block held against a wall, into the hole beside it (group b)
    task_model: slide_block_along_wall_into_hole
    scene: wall_cell
    sensor: lrf
    bindings:
      - {slot: block, object: block}
      - {slot: hole, object: hole_block}
    dimensions: {block_width_mm: 20, hole_width_mm: 20.2}
    clearance_mm: 0.1
    motion: {grasp: [0, 0, 22], approach: [0, 0, 3], depart: [0, 0, 80]}
    uncertainty: {object_position_sigma_mm: 0.3, robot_position_sigma_mm: 0.05}
  - id: pin_into_groove_s6
    title: A 12 mm shaft turned so that its pin enters a 2.1 mm groove (group f)
    task_model: turn_pin_into_groove
    scene: bayonet_cell
    sensor: lrf
    bindings:
      - {slot: shaft, object: shaft, carries: [pin]}
      - {slot: housing, object: housing}
    dimensions: {shaft_radius_mm: 6, pin_length_mm: 4, pin_width_mm: 2, pin_top_z_mm: 6}
    clearance_mm: 0.05
    motion: {grasp: [0, 0, 50], approach: [0, 0, 0], depart: [0, 0, 80]}
    uncertainty: {object_position_sigma_mm: 0.1, robot_position_sigma_mm: 0.03}
