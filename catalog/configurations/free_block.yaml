# yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
schema_version: 1
kind: contact-configuration
id: free_block
title: A block held in free space, no contact
contacts: []
