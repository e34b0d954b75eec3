# yaml-language-server: $schema=../../schemas/sensing-task-model/v1.json
# Abstract sensing task models for the laser range finder, one per vision group of Fig. 5.
# Angles in degrees; theta is the azimuth of the laser's direction (from the sensor towards
# the features) about the vertical, measured from the task's x axis; the laser line is
# horizontal and perpendicular to it, so it crosses edges along x when theta is near 0 or 180.
# As in the paper (section 5), theta is the one free parameter of a template's sensor
# position: each template fixes the elevation (and the standoff is the middle of its range,
# the pose moving along its view within the range where the working area's depth would
# leave out some of the features' points).  Bounds are expressions over the parameters,
# which planning binds to the instance's dimensions.
schema_version: 1
kind: sensing-task-model
entries:
  - id: lrf_block_into_hole
    title: Block into a rectangular hole (group a)
    description: >-
      Both horizontal positions and the rotation: a pair of neighbouring hole edges
      (the paper's section 3.2).  The laser line must cut both edges obliquely.
    sensor_type: slit-laser
    group: a
    shape_family: rectangular_block
    task_models: [insert_block_into_hole]
    sextuplet_change: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 0, 0, 1]]
    observe: {translation: [[1, 0, 0], [0, 1, 0]], rotation: true, rotation_lever_mm: "w / 2"}
    parameters:
      w: {dimension: block_width_mm, min: 5, max: 100}
      h: {dimension: hole_width_mm, min: 5, max: 101}
    features:
      - {id: e1, primitive: straight_edge, on: hole, direction: [1, 0, 0], plane_normal: [0, 0, 1],
         at_mm: ["0", "-h / 2", "0"], size_mm: "h"}
      - {id: e2, primitive: straight_edge, on: hole, direction: [0, 1, 0], plane_normal: [0, 0, 1],
         at_mm: ["-h / 2", "0", "0"], size_mm: "h"}
      - {id: f1, primitive: planar_face, on: block, plane_normal: [0, -1, 0],
         at_mm: ["0", "-w / 2", "w / 2"], size_mm: "w"}
      - {id: f2, primitive: planar_face, on: block, plane_normal: [-1, 0, 0],
         at_mm: ["-w / 2", "0", "w / 2"], size_mm: "w"}
    feasible_positions:
      theta_deg: {min: "20", max: "70"}
      standoff_mm: {min: "150", max: "400"}
      elevation_deg: {min: "35", max: "35"}
      scan_length_mm: "w"
  - id: lrf_block_along_wall_into_hole
    title: Block along a wall into a hole (group b)
    description: >-
      Only the position along the wall: one hole edge perpendicular to the movable
      direction is enough (the paper's section 3.2).
    sensor_type: slit-laser
    group: b
    shape_family: rectangular_block
    task_models: [slide_block_along_wall_into_hole]
    sextuplet_change: [[2, 1, 0, 0, 0, 1], [1, 0, 2, 0, 0, 1]]
    observe: {translation: [[0, 1, 0]], rotation: false}
    parameters:
      w: {dimension: block_width_mm, min: 5, max: 100}
      h: {dimension: hole_width_mm, min: 5, max: 101}
    features:
      - {id: e1, primitive: straight_edge, on: hole, direction: [1, 0, 0], plane_normal: [0, 0, 1],
         at_mm: ["0", "-h / 2", "0"], size_mm: "h"}
    feasible_positions:
      theta_deg: {min: "-30", max: "30"}
      standoff_mm: {min: "150", max: "400"}
      elevation_deg: {min: "45", max: "45"}
      scan_length_mm: "w"
  - id: lrf_screwdriver_on_bolt
    title: Screwdriver tip into a bolt's slot (group c, the paper's Fig. 12)
    description: >-
      The position across the slot and the rotation.  The screwdriver and the bolt
      cannot be observed at once, so only the bolt's slot edges e1' and e2' are
      measured; the bolt's positional uncertainty is the larger one.
    sensor_type: slit-laser
    group: c
    shape_family: blade
    task_models: [put_screwdriver_on_bolt]
    sextuplet_change: [[3, 0, 0, 1, 0, 0], [2, 0, 1, 0, 0, 1]]
    observe: {translation: [[0, 1, 0]], rotation: true, rotation_lever_mm: "b"}
    parameters:
      b: {dimension: bolt_head_radius_mm, min: 2, max: 20}
      s: {dimension: slot_width_mm, min: 0.3, max: 5}
    features:
      - {id: e1p, primitive: straight_edge, on: bolt, direction: [1, 0, 0], plane_normal: [0, 0, 1],
         at_mm: ["0", "-s / 2", "0"], size_mm: "2 * b"}
      - {id: e2p, primitive: straight_edge, on: bolt, direction: [1, 0, 0], plane_normal: [0, 0, 1],
         at_mm: ["0", "s / 2", "0"], size_mm: "2 * b"}
    feasible_positions:
      theta_deg: {min: "-30", max: "30"}
      standoff_mm: {min: "150", max: "400"}
      elevation_deg: {min: "40", max: "40"}
      scan_length_mm: "2 * b"
  - id: lrf_round_peg_into_hole
    title: Round peg into a round hole (group d, the paper's Fig. 8)
    description: >-
      Both horizontal positions: the hole's circular edge e1 and the peg's cylindrical
      face f1.  The gripper's fingers hold the peg from the +y and -y sides; theta is
      limited so that the laser plane through the peg's axis passes beside the fingers,
      whose angular half-width seen from the axis is atan(g / (2 r)).
    sensor_type: slit-laser
    group: d
    shape_family: cylinder
    task_models: [insert_round_peg]
    sextuplet_change: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 1, 0, 0]]
    observe: {translation: [[1, 0, 0], [0, 1, 0]], rotation: false}
    parameters:
      r: {dimension: radius_mm, min: 1, max: 50}
      h: {dimension: hole_radius_mm, min: 1, max: 51}
      g: {dimension: gripper_width_mm, min: 2, max: 60}
    features:
      - {id: e1, primitive: circular_edge, on: hole, plane_normal: [0, 0, 1], size_mm: "h"}
      - {id: f1, primitive: cylindrical_face, on: peg, axis: [0, 0, 1], at_mm: ["0", "0", "2 * r"],
         size_mm: "r"}
    feasible_positions:
      theta_deg: {min: "-90 + atan(g / (2 * r))", max: "90 - atan(g / (2 * r))"}
      standoff_mm: {min: "150", max: "400"}
      elevation_deg: {min: "45", max: "45"}
      scan_length_mm: "4 * r"
  - id: lrf_gear_mating
    title: Gear into mesh (group e, the paper's Fig. 14)
    description: >-
      The rotation only: two flanks on the line joining the gear centres, one of the
      gear's tooth nearest it, one of the fixed gear's tooth that meets it (the paper uses
      virtual edges through a cog and a gap; a flank is a real edge of the same direction).
    sensor_type: slit-laser
    group: e
    shape_family: gear
    task_models: [mate_gears]
    sextuplet_change: [[1, 0, 2, 1, 0, 0], [1, 0, 2, 0, 0, 1]]
    observe: {translation: [], rotation: true, rotation_lever_mm: "p"}
    parameters:
      p: {dimension: pitch_radius_mm, min: 5, max: 100}
      m: {dimension: module_mm, min: 0.2, max: 10}
      zg: {dimension: gear_face_z_mm, min: -500, max: 500}
      zf: {dimension: fixed_gear_face_z_mm, min: -500, max: 500}
    features:
      # a flank runs radially from the root (p - 1.25 m) to the tip (p + m) of its gear, on
      # the gear's top face
      - {id: e1, primitive: straight_edge, on: gear, direction: [1, 0, 0], plane_normal: [0, 0, 1],
         at_mm: ["p - m / 8", "0", "zg"], size_mm: "2.25 * m"}
      - {id: e1p, primitive: straight_edge, on: fixed_gear, direction: [1, 0, 0], plane_normal: [0, 0, 1],
         at_mm: ["p + m / 8", "0", "zf"], size_mm: "2.25 * m"}
    feasible_positions:
      theta_deg: {min: "150", max: "210"}
      standoff_mm: {min: "150", max: "400"}
      elevation_deg: {min: "70", max: "70"}
      scan_length_mm: "p"
  - id: lrf_pin_into_groove
    title: Pinned shaft turned into a groove (group f)
    description: "The axial position, from the housing's top face beside the groove and the pin's top face."
    sensor_type: slit-laser
    group: f
    shape_family: pinned_shaft
    task_models: [turn_pin_into_groove]
    sextuplet_change: [[1, 0, 2, 1, 0, 0], [0, 0, 3, 1, 0, 0]]
    observe: {translation: [[0, 0, 1]], rotation: false}
    parameters:
      s: {dimension: shaft_radius_mm, min: 2, max: 40}
      l: {dimension: pin_length_mm, min: 0.5, max: 40}
      w: {dimension: pin_width_mm, min: 0.5, max: 40}
      t: {dimension: pin_top_z_mm, min: -500, max: 500}
    features:
      # the housing's top face (z = 0) beside the groove, just beyond the pin's reach
      - {id: f1, primitive: planar_face, on: housing, plane_normal: [0, 0, 1],
         at_mm: ["s + 2 * l", "0", "0"], size_mm: "1.5 * l"}
      # the pin's top face (on the shaft's slot, which carries the pin)
      - {id: f2, primitive: planar_face, on: shaft, plane_normal: [0, 0, 1],
         at_mm: ["s + l / 2", "0", "t"], size_mm: "w"}
    feasible_positions:
      theta_deg: {min: "135", max: "225"}
      standoff_mm: {min: "150", max: "400"}
      elevation_deg: {min: "60", max: "60"}
      scan_length_mm: "2 * s"
