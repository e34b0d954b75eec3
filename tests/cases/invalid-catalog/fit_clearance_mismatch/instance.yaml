schema_version: 1
kind: task-instance
entries:
  - id: fit_clearance_mismatch_op
    task_model: insert_round_peg
    scene: fit_clearance_mismatch_cell
    sensor: lrf
    bindings: [{slot: peg, object: peg}, {slot: hole, object: hole_block}]
    dimensions: {radius_mm: 4, hole_radius_mm: 4.02, gripper_width_mm: 8, depth_mm: 15}
    clearance_mm: 0.5
    uncertainty: {object_position_sigma_mm: 0.08, robot_position_sigma_mm: 0.02}
