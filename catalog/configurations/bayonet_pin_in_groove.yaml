# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: bayonet_pin_in_groove
title: The shaft turned so that its pin sits in the circumferential groove (Fig. 5f final)
description: >-
  Turning the shaft about its axis carries the radial pin (2 mm thick, at
  radius 8 mm) into a circumferential groove whose upper and lower walls touch
  the pin: the axial translation becomes constrained while the rotation stays
  free.
contacts:
  - label: shaft-hole
    cylinder:
      axis_point: [0, 0, -20]
      axis: [0, 0, 1]
      radius: 6
      length: 20
      contact: full
  - label: groove lower wall
    normal: [0, 0, 1]
    polygon: [[6, -1, -11], [10, -1, -11], [10, 1, -11], [6, 1, -11]]
  - label: groove upper wall
    normal: [0, 0, -1]
    polygon: [[6, -1, -9], [6, 1, -9], [10, 1, -9], [10, -1, -9]]
