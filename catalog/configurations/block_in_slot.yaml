# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: block_in_slot
title: A 20 mm block in a slot between two walls (Fig. 3b and 3c final)
contacts:
  - label: right wall
    normal: [-1, 0, 0]
    polygon: [[10, -10, -10], [10, 10, -10], [10, 10, 10], [10, -10, 10]]
  - label: left wall
    normal: [1, 0, 0]
    polygon: [[-10, -10, -10], [-10, -10, 10], [-10, 10, 10], [-10, 10, -10]]
