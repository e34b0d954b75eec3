schema_version: 1
kind: sensing-task-model
entries:
  - id: template_bound_range
    sensor: lrf
    group: d
    shape_family: cylinder
    task_models: [insert_round_peg]
    sextuplet_change: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 1, 0, 0]]
    observe: {translation: [[1, 0, 0], [0, 1, 0]], rotation: false}
    parameters:
      r: {dimension: radius_mm, min: 1, max: 50}
    features:
      - {id: e1, primitive: circular_edge, on: hole, plane_normal: [0, 0, 1], size_mm: "r"}
    feasible_positions:
      theta_deg: {min: "-60", max: "80"}
      standoff_mm: {min: "150", max: "400"}
      elevation_deg: {min: "30", max: "60 + r"}
      scan_length_mm: "20 - r"
