# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: block_on_wall
title: A 20 mm block pressed against a wall on its right (Fig. 3a final, 3b initial)
reference_point: [0, 0, 0]
contacts:
  - label: right wall
    normal: [-1, 0, 0]
    polygon: [[10, -10, -10], [10, 10, -10], [10, 10, 10], [10, -10, 10]]
