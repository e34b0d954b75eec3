schema_version: 1
kind: contact-configuration
rotation_axis: [0, 0, 1]      # optional; default vertical
reference_point: [0, 0, 0]    # optional; the manipulated object's reference point
contacts:
  - point: [0.0, 0.0, 0.0]    # a point contact
    normal: [0, 0, 1]         # environment surface normal, pointing towards the object
