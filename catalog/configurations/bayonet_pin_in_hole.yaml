# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: bayonet_pin_in_hole
title: A shaft with a radial pin, in a round hole, the pin in the hole's axial slot (Fig. 5f initial)
contacts:
  - label: shaft-hole
    cylinder:
      axis_point: [0, 0, -20]
      axis: [0, 0, 1]
      radius: 6
      length: 20
      contact: full
