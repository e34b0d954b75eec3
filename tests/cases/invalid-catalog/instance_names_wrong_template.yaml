schema_version: 1
kind: task-instance
entries:
  - id: peg_with_block_template
    task_model: insert_round_peg
    scene: peg_cell
    sensor: lrf
    sensing_task_model: lrf_block_into_hole
    bindings: [{slot: peg, object: peg}, {slot: hole, object: hole_block}]
    dimensions: {radius_mm: 5, hole_radius_mm: 5.05, gripper_width_mm: 8, depth_mm: 15}
    clearance_mm: 0.05
    uncertainty: {object_position_sigma_mm: 0.08, robot_position_sigma_mm: 0.02}
