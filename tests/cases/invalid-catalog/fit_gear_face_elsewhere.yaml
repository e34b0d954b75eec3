schema_version: 1
kind: task-instance
entries:
  - id: gear_face_elsewhere
    task_model: mate_gears
    scene: gear_cell
    sensor: lrf
    bindings:
      - {slot: gear, object: gear}
      - {slot: fixed_gear, object: fixed_gear}
    dimensions: {pitch_radius_mm: 20, module_mm: 1, teeth: 40,
                 gear_face_z_mm: -6, fixed_gear_face_z_mm: -20}
    clearance_mm: 0.05
    motion: {grasp: [0, 0, 20], approach: [0, 0, 2], depart: [0, 0, 50]}
    uncertainty: {object_position_sigma_mm: 0.02, robot_position_sigma_mm: 0.02}
