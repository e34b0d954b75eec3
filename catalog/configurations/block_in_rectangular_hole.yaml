# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: block_in_rectangular_hole
title: A 20 mm block inside a rectangular hole, touching its four walls (Fig. 5a, 5b final)
contacts:
  - label: hole wall +x
    normal: [-1, 0, 0]
    polygon: [[10, -10, -10], [10, 10, -10], [10, 10, 0], [10, -10, 0]]
  - label: hole wall -x
    normal: [1, 0, 0]
    polygon: [[-10, -10, -10], [-10, -10, 0], [-10, 10, 0], [-10, 10, -10]]
  - label: hole wall +y
    normal: [0, -1, 0]
    polygon: [[-10, 10, -10], [-10, 10, 0], [10, 10, 0], [10, 10, -10]]
  - label: hole wall -y
    normal: [0, 1, 0]
    polygon: [[-10, -10, -10], [10, -10, -10], [10, -10, 0], [-10, -10, 0]]
