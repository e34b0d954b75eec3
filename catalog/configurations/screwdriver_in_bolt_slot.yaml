# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: screwdriver_in_bolt_slot
title: Screwdriver tip in the slot of a bolt head, touching both slot walls (Fig. 12 final)
description: >-
  The blade is 6 mm wide (x) and 1 mm thick (y); faces f1 and f2 of the blade
  touch the slot walls f1' and f2' over the 2 mm of blade inside the slot.  The
  tip does not touch the slot bottom.  The reference point is on the
  screwdriver axis.
contacts:
  - label: f1-f1'
    normal: [0, 1, 0]
    polygon: [[-3, -0.5, -2], [3, -0.5, -2], [3, -0.5, 0], [-3, -0.5, 0]]
  - label: f2-f2'
    normal: [0, -1, 0]
    polygon: [[-3, 0.5, -2], [-3, 0.5, 0], [3, 0.5, 0], [3, 0.5, -2]]
