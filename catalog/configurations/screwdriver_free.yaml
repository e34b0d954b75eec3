# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: screwdriver_free
title: The screwdriver tip above the bolt, no contact (Fig. 12 initial)
reference_point: [0, 0, 0]
contacts: []
