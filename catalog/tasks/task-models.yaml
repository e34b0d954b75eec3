# yaml-language-server: $schema=../../schemas/task-model/v1.json
# Abstract task models: the operations of the paper's experiments (screwdriver on a bolt,
# gear mating) and one typical operation of each vision group of Fig. 5.  Each declares
# its sextuplet change; `apo-kb validate` checks it against the contact analysis of the
# two configurations.
schema_version: 1
kind: task-model
entries:
  - id: insert_block_into_hole
    title: Insert a rectangular block into a rectangular hole (group a)
    task: insert
    transition:
      initial: free_block
      final: block_in_rectangular_hole
      sextuplet_change: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 0, 0, 1]]
    slots:
      - {name: block, role: manipulated, shape_family: rectangular_block,
         measures: {block_width_mm: size_x_mm}}
      - {name: hole, role: environment, shape_family: rectangular_block,
         measures: {hole_width_mm: opening_x_mm}}
    relations:
      - {type: face_contact, between: [block, hole]}
    motion_macro: {name: approach_insert, parameters: [grasp, approach, depart]}
    dimensions: [block_width_mm, hole_width_mm]
    clearance_mm: "(hole_width_mm - block_width_mm) / 2"

  - id: slide_block_along_wall_into_hole
    title: Slide a block held against a wall down into a hole beside it (group b)
    task: insert
    transition:
      initial: block_on_wall
      final: block_in_rectangular_hole
      sextuplet_change: [[2, 1, 0, 0, 0, 1], [1, 0, 2, 0, 0, 1]]
    slots:
      - {name: block, role: manipulated, shape_family: rectangular_block,
         measures: {block_width_mm: size_x_mm}}
      - {name: hole, role: environment, shape_family: rectangular_block,
         measures: {hole_width_mm: opening_x_mm}}
    relations:
      - {type: face_contact, between: [block, hole]}
    motion_macro: {name: approach_push, parameters: [grasp, approach, depart]}
    dimensions: [block_width_mm, hole_width_mm]
    clearance_mm: "(hole_width_mm - block_width_mm) / 2"

  - id: put_screwdriver_on_bolt
    title: Put the tip of a screwdriver into the slot of a bolt head (group c, Fig. 12)
    task: mate
    transition:
      initial: screwdriver_free
      final: screwdriver_in_bolt_slot
      sextuplet_change: [[3, 0, 0, 1, 0, 0], [2, 0, 1, 0, 0, 1]]
    slots:
      - {name: screwdriver, role: manipulated, shape_family: blade}
      - {name: bolt, role: environment, shape_family: cylinder,
         measures: {slot_width_mm: opening_y_mm}}
    relations:
      - {type: face_contact, between: [screwdriver, bolt]}
    motion_macro: {name: approach_insert, parameters: [grasp, approach, depart]}
    dimensions: [slot_width_mm, blade_thickness_mm]
    clearance_mm: "(slot_width_mm - blade_thickness_mm) / 2"

  - id: insert_round_peg
    title: Insert a round peg into a round hole (group d, Fig. 8)
    task: insert
    transition:
      initial: peg_free
      final: peg_in_round_hole
      sextuplet_change: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 1, 0, 0]]
    slots:
      - {name: peg, role: manipulated, shape_family: cylinder, measures: {radius_mm: radius_mm}}
      - {name: hole, role: environment, shape_family: cylinder,
         measures: {hole_radius_mm: inner_radius_mm}}
    relations:
      - {type: coaxial, between: [peg, hole]}
    motion_macro: {name: approach_insert, parameters: [grasp, approach, depart]}
    dimensions: [radius_mm, hole_radius_mm]
    clearance_mm: "hole_radius_mm - radius_mm"

  - id: mate_gears
    title: Slide a gear down its shaft into mesh with a fixed gear (group e, Fig. 14)
    task: mate
    transition:
      initial: gear_on_shaft
      final: gear_meshed
      sextuplet_change: [[1, 0, 2, 1, 0, 0], [1, 0, 2, 0, 0, 1]]
    slots:
      - {name: gear, role: manipulated, shape_family: gear,
         measures: {module_mm: module_mm, teeth: teeth, pitch_radius_mm: pitch_radius_mm,
                    gear_face_z_mm: top_z_mm}}
      - {name: fixed_gear, role: environment, shape_family: gear,
         measures: {fixed_gear_face_z_mm: top_z_mm}}
    relations:
      - {type: in_mesh, between: [gear, fixed_gear]}
    motion_macro: {name: approach_insert, parameters: [grasp, approach, depart]}
    # the faces' heights place the flanks the sensor measures (where the gears are now)
    dimensions: [module_mm, teeth, pitch_radius_mm, gear_face_z_mm, fixed_gear_face_z_mm]

  - id: turn_pin_into_groove
    title: Turn a pinned shaft so that its pin enters a circumferential groove (group f)
    task: turn
    transition:
      initial: bayonet_pin_in_hole
      final: bayonet_pin_in_groove
      sextuplet_change: [[1, 0, 2, 1, 0, 0], [0, 0, 3, 1, 0, 0]]
    slots:
      - {name: shaft, role: manipulated, shape_family: pinned_shaft,
         measures: {shaft_radius_mm: radius_mm}}
      - {name: housing, role: environment, shape_family: cylinder}
    relations:
      - {type: coaxial, between: [shaft, housing]}
    motion_macro: {name: approach_rotate, parameters: [grasp, approach, depart]}
    # the pin (carried by the shaft): how far it stands out of the shaft, its width, and the
    # height of its top face; no slot binds the pin, so validate does not check these
    # against the scene
    dimensions: [shaft_radius_mm, pin_length_mm, pin_width_mm, pin_top_z_mm]
