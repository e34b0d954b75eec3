schema_version: 1
kind: task-model
entries:
  - id: peg_claimed_as_block
    task: insert
    transition:
      initial: peg_free
      final: peg_in_round_hole
      sextuplet_change: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 0, 0, 1]]
    slots: [{name: peg, role: manipulated, shape_family: cylinder}]
    motion_macro: {name: approach_insert, parameters: [grasp]}
