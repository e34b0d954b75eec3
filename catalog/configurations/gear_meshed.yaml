# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: gear_meshed
title: The gear meshed with the fixed gear, a tooth between two of its teeth (Fig. 14 final)
description: >-
  At the pitch point (20, 0) on the line joining the gear centres, the fixed
  gear's two flanks touch the gear's tooth along its 10 mm width; the flank
  normals lie along the lines of action of a 20 degree pressure angle.
contacts:
  - label: bore-shaft
    cylinder:
      axis_point: [0, 0, -5]
      axis: [0, 0, 1]
      radius: 4
      length: 10
      contact: full
      surface: shaft
  - {label: flank 1 bottom, point: [20, 0, -5], normal: [-0.34202014, 0.93969262, 0]}
  - {label: flank 1 top, point: [20, 0, 5], normal: [-0.34202014, 0.93969262, 0]}
  - {label: flank 2 bottom, point: [20, 0, -5], normal: [-0.34202014, -0.93969262, 0]}
  - {label: flank 2 top, point: [20, 0, 5], normal: [-0.34202014, -0.93969262, 0]}
