# yaml-language-server: $schema=../../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: peg_free
title: A round peg of radius 5 mm above its hole, no contact (Fig. 5d, Fig. 8 initial)
contacts: []
