# The probe of 2026-12-25 (docs/calibration.md): 14 operations outside the calibration
# study's design, written from the docs.  The sd_*, rh_* and gm_* entries are the bundled
# operations with other rotation (and position) errors.
#   apo-kb simulate --catalog benchmarks/probe/cells.yaml benchmarks/probe/operations.yaml \
#       --trials 200 --candidates 3 --jobs 2
schema_version: 1
kind: task-instance
entries:
- id: nu_mesh_peg
  title: 8 mm chamfered mesh peg, 0.03 mm clearance
  task_model: insert_round_peg
  scene: nu_mesh_cell
  sensor: lrf
  bindings:
  - slot: peg
    object: peg
  - slot: hole
    object: plate
  dimensions:
    radius_mm: 4
    hole_radius_mm: 4.03
    gripper_width_mm: 6
    depth_mm: 20
  clearance_mm: 0.03
  motion:
    grasp:
    - 0
    - 0
    - 30
    approach:
    - 0
    - 0
    - 4
    depart:
    - 0
    - 0
    - 60
  uncertainty:
    object_position_sigma_mm: 0.06
    robot_position_sigma_mm: 0.02
- id: nu_gear_z24
  title: A 24-tooth gear into mesh with a 30-tooth gear
  task_model: mate_gears
  scene: nu_gear_cell
  sensor: lrf
  bindings:
  - slot: gear
    object: gear
  - slot: fixed_gear
    object: fixed_gear
  dimensions:
    pitch_radius_mm: 18
    module_mm: 1.5
    teeth: 24
    gear_face_z_mm: -8
    fixed_gear_face_z_mm: -20
  clearance_mm: 0.06
  motion:
    grasp:
    - 0
    - 0
    - 20
    approach:
    - 0
    - 0
    - 2
    depart:
    - 0
    - 0
    - 50
  uncertainty:
    object_position_sigma_mm: 0.03
    robot_position_sigma_mm: 0.02
    object_rotation_sigma_deg: 2
- id: nu_screw_rot2
  title: screwdriver, bolt turned by 2 deg sigma
  task_model: put_screwdriver_on_bolt
  scene: screwdriver_cell
  sensor: lrf
  bindings:
  - slot: screwdriver
    object: screwdriver
  - slot: bolt
    object: bolt
  dimensions:
    bolt_head_radius_mm: 6
    slot_width_mm: 1.2
    blade_thickness_mm: 1.0
  clearance_mm: 0.1
  motion:
    grasp:
    - 0
    - 0
    - 100
    approach:
    - 0
    - 0
    - 3
    depart:
    - 0
    - 0
    - 60
  uncertainty:
    object_position_sigma_mm: 0.2
    robot_position_sigma_mm: 0.03
    object_rotation_sigma_deg: 2
- id: nu_screw_rot12
  title: screwdriver, bolt turned by 12 deg sigma
  task_model: put_screwdriver_on_bolt
  scene: screwdriver_cell
  sensor: lrf
  bindings:
  - slot: screwdriver
    object: screwdriver
  - slot: bolt
    object: bolt
  dimensions:
    bolt_head_radius_mm: 6
    slot_width_mm: 1.2
    blade_thickness_mm: 1.0
  clearance_mm: 0.1
  motion:
    grasp:
    - 0
    - 0
    - 100
    approach:
    - 0
    - 0
    - 3
    depart:
    - 0
    - 0
    - 60
  uncertainty:
    object_position_sigma_mm: 0.4
    robot_position_sigma_mm: 0.05
    object_rotation_sigma_deg: 12
- bindings: &id001
  - object: screwdriver
    slot: screwdriver
  - object: bolt
    slot: bolt
  clearance_mm: 0.1
  dimensions: &id002
    blade_thickness_mm: 1.0
    bolt_head_radius_mm: 6
    slot_width_mm: 1.2
  id: sd_r1_s01
  motion: &id003
    approach:
    - 0
    - 0
    - 3
    depart:
    - 0
    - 0
    - 60
    grasp:
    - 0
    - 0
    - 100
  scene: screwdriver_cell
  sensor: lrf
  task_model: put_screwdriver_on_bolt
  title: A 6 mm screwdriver blade into the 1.2 mm slot of an M8 bolt head
  uncertainty:
    object_position_sigma_mm: 0.1
    object_rotation_sigma_deg: 1
    robot_position_sigma_mm: 0.05
- bindings: *id001
  clearance_mm: 0.1
  dimensions: *id002
  id: sd_r1_s04
  motion: *id003
  scene: screwdriver_cell
  sensor: lrf
  task_model: put_screwdriver_on_bolt
  title: A 6 mm screwdriver blade into the 1.2 mm slot of an M8 bolt head
  uncertainty:
    object_position_sigma_mm: 0.4
    object_rotation_sigma_deg: 1
    robot_position_sigma_mm: 0.05
- bindings: *id001
  clearance_mm: 0.1
  dimensions: *id002
  id: sd_r2_s01
  motion: *id003
  scene: screwdriver_cell
  sensor: lrf
  task_model: put_screwdriver_on_bolt
  title: A 6 mm screwdriver blade into the 1.2 mm slot of an M8 bolt head
  uncertainty:
    object_position_sigma_mm: 0.1
    object_rotation_sigma_deg: 2
    robot_position_sigma_mm: 0.05
- bindings: *id001
  clearance_mm: 0.1
  dimensions: *id002
  id: sd_r2_s04
  motion: *id003
  scene: screwdriver_cell
  sensor: lrf
  task_model: put_screwdriver_on_bolt
  title: A 6 mm screwdriver blade into the 1.2 mm slot of an M8 bolt head
  uncertainty:
    object_position_sigma_mm: 0.4
    object_rotation_sigma_deg: 2
    robot_position_sigma_mm: 0.05
- bindings: *id001
  clearance_mm: 0.1
  dimensions: *id002
  id: sd_r3_s01
  motion: *id003
  scene: screwdriver_cell
  sensor: lrf
  task_model: put_screwdriver_on_bolt
  title: A 6 mm screwdriver blade into the 1.2 mm slot of an M8 bolt head
  uncertainty:
    object_position_sigma_mm: 0.1
    object_rotation_sigma_deg: 3
    robot_position_sigma_mm: 0.05
- bindings: *id001
  clearance_mm: 0.1
  dimensions: *id002
  id: sd_r3_s04
  motion: *id003
  scene: screwdriver_cell
  sensor: lrf
  task_model: put_screwdriver_on_bolt
  title: A 6 mm screwdriver blade into the 1.2 mm slot of an M8 bolt head
  uncertainty:
    object_position_sigma_mm: 0.4
    object_rotation_sigma_deg: 3
    robot_position_sigma_mm: 0.05
- bindings: &id004
  - object: block
    slot: block
  - object: hole_block
    slot: hole
  clearance_mm: 0.1
  dimensions: &id005
    block_width_mm: 20
    hole_width_mm: 20.2
  id: rh_r03
  motion: &id006
    approach:
    - 0
    - 0
    - 3
    depart:
    - 0
    - 0
    - 80
    grasp:
    - 0
    - 0
    - 22
  scene: block_cell
  sensor: lrf
  task_model: insert_block_into_hole
  title: A 20 mm block into a rectangular hole with 0.1 mm clearance per side (group a)
  uncertainty:
    object_position_sigma_mm: 0.12
    object_rotation_sigma_deg: 0.3
    robot_position_sigma_mm: 0.03
- bindings: &id007
  - object: gear
    slot: gear
  - object: fixed_gear
    slot: fixed_gear
  clearance_mm: 0.05
  dimensions: &id008
    fixed_gear_face_z_mm: -20
    gear_face_z_mm: -8
    module_mm: 1
    pitch_radius_mm: 20
    teeth: 40
  id: gm_r03
  motion: &id009
    approach:
    - 0
    - 0
    - 2
    depart:
    - 0
    - 0
    - 50
    grasp:
    - 0
    - 0
    - 20
  scene: gear_cell
  sensor: lrf
  task_model: mate_gears
  title: A module-1, 40-tooth gear into mesh with 0.05 mm backlash per flank
  uncertainty:
    object_position_sigma_mm: 0.02
    object_rotation_sigma_deg: 0.3
    robot_position_sigma_mm: 0.02
- bindings: *id004
  clearance_mm: 0.1
  dimensions: *id005
  id: rh_r25
  motion: *id006
  scene: block_cell
  sensor: lrf
  task_model: insert_block_into_hole
  title: A 20 mm block into a rectangular hole with 0.1 mm clearance per side (group a)
  uncertainty:
    object_position_sigma_mm: 0.12
    object_rotation_sigma_deg: 2.5
    robot_position_sigma_mm: 0.03
- bindings: *id007
  clearance_mm: 0.05
  dimensions: *id008
  id: gm_r25
  motion: *id009
  scene: gear_cell
  sensor: lrf
  task_model: mate_gears
  title: A module-1, 40-tooth gear into mesh with 0.05 mm backlash per flank
  uncertainty:
    object_position_sigma_mm: 0.02
    object_rotation_sigma_deg: 2.5
    robot_position_sigma_mm: 0.02
