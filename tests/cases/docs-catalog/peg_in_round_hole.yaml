# yaml-language-server: $schema=../../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: peg_in_round_hole
title: A round peg of radius 5 mm in a round hole, touching all round over 15 mm (Fig. 5d final)
contacts:
  - label: peg-hole
    cylinder:
      axis_point: [0, 0, -15]
      axis: [0, 0, 1]
      radius: 5
      length: 15
      contact: full
