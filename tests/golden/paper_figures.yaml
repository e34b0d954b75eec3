# Golden transitions from the paper's figures.  Expected values are read off the paper
# (sextuplets printed in Fig. 3, Fig. 5 and Fig. 12) and off the geometry of the example
# files (which direction the new constraint is in), not from apo_kb's output.
fig3:
  # translation-only analysis: triplets, and the translations to observe
  - name: (a) approach to a wall
    initial: free_block
    final: block_on_wall
    triplets: [[3, 0, 0], [2, 1, 0]]
    observe_translation: []
  - name: (b) slide into a slot beside a wall
    initial: block_on_wall
    final: block_in_slot
    triplets: [[2, 1, 0], [2, 0, 1]]
    observe_translation: []
  - name: (c) drop into a slot
    initial: free_block
    final: block_in_slot
    triplets: [[3, 0, 0], [2, 0, 1]]
    observe_translation: [[1, 0, 0]]
fig5:
  - group: a
    initial: free_block
    final: block_in_rectangular_hole
    sextuplets: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 0, 0, 1]]
    observe_translation: [[1, 0, 0], [0, 1, 0]]
    observe_rotation: true
  - group: b
    initial: block_on_wall
    final: block_in_rectangular_hole
    sextuplets: [[2, 1, 0, 0, 0, 1], [1, 0, 2, 0, 0, 1]]
    observe_translation: [[0, 1, 0]]   # along the wall: the wall already fixes x
    observe_rotation: false
  - group: c
    initial: screwdriver_free
    final: screwdriver_in_bolt_slot
    sextuplets: [[3, 0, 0, 1, 0, 0], [2, 0, 1, 0, 0, 1]]
    observe_translation: [[0, 1, 0]]   # across the slot
    observe_rotation: true
  - group: d
    initial: peg_free
    final: peg_in_round_hole
    sextuplets: [[3, 0, 0, 1, 0, 0], [1, 0, 2, 1, 0, 0]]
    observe_translation: [[1, 0, 0], [0, 1, 0]]
    observe_rotation: false
  - group: e
    initial: gear_on_shaft
    final: gear_meshed
    sextuplets: [[1, 0, 2, 1, 0, 0], [1, 0, 2, 0, 0, 1]]
    observe_translation: []
    observe_rotation: true
  - group: f
    initial: bayonet_pin_in_hole
    final: bayonet_pin_in_groove
    sextuplets: [[1, 0, 2, 1, 0, 0], [0, 0, 3, 1, 0, 0]]
    observe_translation: [[0, 0, 1]]   # along the axis
    observe_rotation: false
