schema_version: 1
kind: task-instance
entries:
  - id: instance_carries_unknown_object
    task_model: insert_round_peg
    scene: peg_cell
    sensor: lrf
    bindings:
      - {slot: peg, object: peg, carries: [gripper, collar]}
      - {slot: hole, object: hole_block}
    dimensions: {radius_mm: 5, hole_radius_mm: 5.05, gripper_width_mm: 8}
    clearance_mm: 0.05
    uncertainty: {object_position_sigma_mm: 0.3, robot_position_sigma_mm: 0.05}
