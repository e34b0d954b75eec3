schema_version: 1
kind: sensing-task-model
entries:
  - id: template_scan_pitch_camera
    sensor_type: depth-camera
    group: d
    shape_family: cylinder
    task_models: [insert_round_peg]
    sextuplet_change: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 1, 0, 0]]
    observe: {translation: [[1, 0, 0], [0, 1, 0]], rotation: false}
    parameters:
      r: {dimension: radius_mm, min: 1, max: 50}
    features:
      - {id: e1, primitive: camera_circular_edge, on: hole, plane_normal: [0, 0, 1], size_mm: "r"}
    feasible_positions:
      theta_deg: {min: "-60", max: "60"}
      standoff_mm: {min: "100", max: "5000"}
      elevation_deg: {min: "30", max: "60"}
      scan_length_mm: "4 * r"
      scan_pitch_mm: "r / 4"
