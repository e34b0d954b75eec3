# yaml-language-server: $schema=../../schemas/paper-reference/v1.json
# The published figures apo_kb is compared with.  They are typed in from the paper and only
# ever shown beside the counts apo_kb derives; nothing is computed from them.
schema_version: 1
kind: paper-reference
entries:
  - id: miura_ikeuchi
    title: Task-oriented generation of visual sensing strategies
    citation: >-
      J. Miura and K. Ikeuchi, "Task-oriented generation of visual sensing strategies in
      assembly tasks", IEEE Trans. PAMI 20(2), 1998 (conference version: ICCV 1995).
    polyhedral: {states: 10, transitions: 13, vision: 4}
    extended: {transitions: 85, vision: 19, groups: 6}
    groups:
      - letter: a
        initial: [3, 0, 0, 1, 0, 0]
        final: [1, 0, 2, 0, 0, 1]
        example_initial: free_block
        example_final: block_in_rectangular_hole
        description: A free block into a rectangular hole; observe both horizontal positions and the rotation.
      - letter: b
        initial: [2, 1, 0, 0, 0, 1]
        final: [1, 0, 2, 0, 0, 1]
        example_initial: block_on_wall
        example_final: block_in_rectangular_hole
        description: A block held against a wall into a hole beside it; observe the position along the wall.
      - letter: c
        initial: [3, 0, 0, 1, 0, 0]
        final: [2, 0, 1, 0, 0, 1]
        example_initial: screwdriver_free
        example_final: screwdriver_in_bolt_slot
        description: A screwdriver tip into the slot of a bolt; observe the position across the slot and the rotation.
      - letter: d
        initial: [3, 0, 0, 1, 0, 0]
        final: [1, 0, 2, 1, 0, 0]
        example_initial: peg_free
        example_final: peg_in_round_hole
        description: A round peg into a round hole; observe both horizontal positions.
      - letter: e
        initial: [1, 0, 2, 1, 0, 0]
        final: [1, 0, 2, 0, 0, 1]
        example_initial: gear_on_shaft
        example_final: gear_meshed
        description: A gear on its shaft into mesh; observe the rotation only.
      - letter: f
        initial: [1, 0, 2, 1, 0, 0]
        final: [0, 0, 3, 1, 0, 0]
        example_initial: bayonet_pin_in_hole
        example_final: bayonet_pin_in_groove
        description: A shaft turned so its pin enters a circumferential groove; observe the axial position.
