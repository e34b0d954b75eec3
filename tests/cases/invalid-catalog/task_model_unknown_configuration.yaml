schema_version: 1
kind: task-model
entries:
  - id: peg_to_nowhere
    task: insert
    transition:
      initial: peg_free
      final: peg_in_round_hol
      sextuplet_change: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 1, 0, 0]]
    slots: [{name: peg, role: manipulated, shape_family: cylinder}]
    motion_macro: {name: approach_insert, parameters: [grasp]}
