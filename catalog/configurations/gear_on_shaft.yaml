# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: gear_on_shaft
title: A gear on its shaft, before its teeth mesh with the fixed gear (Fig. 14 initial)
description: >-
  The gear (bore radius 4 mm, pitch radius 20 mm) slides on a shaft along the
  vertical axis; it touches the shaft all round.  The fixed gear's centre lies
  on the +x side.
contacts:
  - label: bore-shaft
    cylinder:
      axis_point: [0, 0, -5]
      axis: [0, 0, 1]
      radius: 4
      length: 10
      contact: full
      surface: shaft
