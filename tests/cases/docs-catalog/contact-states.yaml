# yaml-language-server: $schema=../../../schemas/contact-states/v1.json
# The ten translational contact states (Ikeuchi and Suehiro; Miura and Ikeuchi, section 2.2).
# Each example is analysed by the engine when the catalogue is validated: the declared
# triplet and region must be what the example's contacts give.
schema_version: 1
kind: contact-states
entries:
  - id: free
    triplet: [3, 0, 0]
    region: whole sphere
    description: "No contact: every translation keeps the (empty) contact state."
    example: []
  - id: one_face
    triplet: [2, 1, 0]
    region: hemisphere
    description: "Resting on one face (Fig. 1)."
    example:
      - {point: [0, 0, -10], normal: [0, 0, 1]}
  - id: two_opposite_faces
    triplet: [2, 0, 1]
    region: great circle
    description: "Between two opposite faces (Fig. 2): one direction constrained."
    example:
      - {point: [0, 0, -10], normal: [0, 0, 1]}
      - {point: [0, 0, 10], normal: [0, 0, -1]}
  - id: two_faces
    triplet: [1, 2, 0]
    region: lune
    description: "Against two non-parallel faces, e.g. in a corner of floor and wall."
    example:
      - {point: [0, 0, -10], normal: [0, 0, 1]}
      - {point: [-10, 0, 0], normal: [1, 0, 0]}
  - id: slot_on_floor
    triplet: [1, 1, 1]
    region: half circle
    description: "On a floor between two opposite walls: one direction free, one detaching, one constrained."
    example:
      - {point: [-10, 0, 0], normal: [1, 0, 0]}
      - {point: [10, 0, 0], normal: [-1, 0, 0]}
      - {point: [0, 0, -10], normal: [0, 0, 1]}
  - id: closed_slot
    triplet: [1, 0, 2]
    region: two antipodal points
    description: "Inside a tunnel: only the motion along it is free (a closed slot or a hole)."
    example:
      - {point: [-10, 0, 0], normal: [1, 0, 0]}
      - {point: [10, 0, 0], normal: [-1, 0, 0]}
      - {point: [0, -10, 0], normal: [0, 1, 0]}
      - {point: [0, 10, 0], normal: [0, -1, 0]}
  - id: corner
    triplet: [0, 3, 0]
    region: spherical polygon
    description: "In a corner of three faces: every motion detaches."
    example:
      - {point: [-10, 0, 0], normal: [1, 0, 0]}
      - {point: [0, -10, 0], normal: [0, 1, 0]}
      - {point: [0, 0, -10], normal: [0, 0, 1]}
  - id: slot_end
    triplet: [0, 2, 1]
    region: arc
    description: "In a slot on a floor against its end wall."
    example:
      - {point: [-10, 0, 0], normal: [1, 0, 0]}
      - {point: [10, 0, 0], normal: [-1, 0, 0]}
      - {point: [0, -10, 0], normal: [0, 1, 0]}
      - {point: [0, 0, -10], normal: [0, 0, 1]}
  - id: blind_hole
    triplet: [0, 1, 2]
    region: one point
    description: "At the bottom of a blind hole: only lifting out is possible."
    example:
      - {point: [-10, 0, 0], normal: [1, 0, 0]}
      - {point: [10, 0, 0], normal: [-1, 0, 0]}
      - {point: [0, -10, 0], normal: [0, 1, 0]}
      - {point: [0, 10, 0], normal: [0, -1, 0]}
      - {point: [0, 0, -10], normal: [0, 0, 1]}
  - id: enclosed
    triplet: [0, 0, 3]
    region: nothing
    description: "Enclosed on all six sides: no translation is possible."
    example:
      - {point: [-10, 0, 0], normal: [1, 0, 0]}
      - {point: [10, 0, 0], normal: [-1, 0, 0]}
      - {point: [0, -10, 0], normal: [0, 1, 0]}
      - {point: [0, 10, 0], normal: [0, -1, 0]}
      - {point: [0, 0, -10], normal: [0, 0, 1]}
      - {point: [0, 0, 10], normal: [0, 0, -1]}
