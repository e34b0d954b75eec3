# The hostile-input corpus (docs/reliability.md): each case runs the real CLI in a fresh
# workspace holding a copy of the bundled catalogue (cat/), the small docs catalogue
# (small/), a valid configuration (ok.yaml) and an unrelated file (unrelated.txt).
#   argv      the command line
#   exit      the exit code it must give
#   expect    strings the output (stdout and stderr together) must contain; "{bundled}"
#             stands for the bundled catalogue's file count ("{bundled+1}" for one more)
#   absent    strings it must not contain ("Traceback" is always checked)
#   files     files to create first: text, or {generator: argument} (see test_hostile.py)
#   patch     [file, old, new]: replace text in a workspace file first
#   fifo, link, mkdir   special files to create first (link: [name, target])
#   writes    paths the run may create or change; every other file must stay byte-identical
#   isolate   run in a child process with a 3 GiB address-space limit and a time limit
cases:
  # ---- outputs: nothing of the user's is ever overwritten or deleted ------------------
  - {id: site_onto_its_catalogue, argv: [docs, build, --no-bundled, --catalog, cat, -o, cat], exit: 2,
     expect: ["cat: refused: it is a catalogue folder of this run; nothing was written"]}
  - {id: site_onto_the_working_folder, argv: [docs, build, --no-bundled, --catalog, cat, -o, .], exit: 2,
     expect: ["refused: it holds a catalogue folder of this run"]}
  - {id: site_onto_catalogue_parent_by_dotdot, argv: [docs, build, --no-bundled, --catalog, cat, -o, cat/..], exit: 2,
     expect: ["refused: it holds a catalogue folder of this run"]}
  - {id: site_onto_a_file, argv: [docs, build, --no-bundled, --catalog, small, -o, unrelated.txt], exit: 2,
     expect: ["unrelated.txt: refused: it is a file; the site is a folder"]}
  - {id: site_onto_a_user_folder, argv: [docs, build, --no-bundled, --catalog, small, -o, mine], exit: 2,
     files: {mine/notes.txt: "my notes\n"},
     expect: ["mine: refused: the folder holds files that are not an apo-kb site"]}
  - {id: site_onto_a_catalogue_file, argv: [docs, build, --no-bundled, --catalog, cat, -o, cat/sensors/lrf.yaml], exit: 2,
     expect: ["refused: it is an input of this run"]}
  - {id: site_into_proc, argv: [docs, build, --no-bundled, --catalog, small, -o, /proc/apo-kb-site], exit: 2,
     expect: ["/proc/apo-kb-site: cannot write there"]}
  - {id: site_into_a_new_folder, argv: [docs, build, --no-bundled, --catalog, small, -o, new/site], exit: 0,
     writes: [new], expect: ["wrote"]}
  - {id: site_into_an_empty_folder, argv: [docs, build, --no-bundled, --catalog, small, -o, empty], exit: 0,
     mkdir: [empty], writes: [empty], expect: ["wrote"]}
  - {id: site_over_a_previous_site, argv: [docs, build, --no-bundled, --catalog, small, -o, old], exit: 0,
     files: {old/.apo-kb-site: "apo-kb site\n", old/index.html: "old\n"}, writes: [old],
     expect: ["wrote"]}
  - {id: site_over_a_site_built_before_the_marker, argv: [docs, build, --no-bundled, --catalog, small, -o, old], exit: 0,
     files: {old/index.html: "old\n", old/search-index.js: "x\n", old/assets/site.css: "x\n"},
     writes: [old], expect: ["wrote"]}
  - {id: plan_over_the_instances_it_reads, exit: 2,
     argv: [plan, --no-bundled, --catalog, cat, --format, json, -o, cat/instances/task-instances.yaml],
     expect: ["refused: it is an input of this run"]}
  - {id: plan_over_an_instance_file_named, exit: 2,
     argv: [plan, --no-bundled, --catalog, cat, extra.yaml, --format, json, -o, extra.yaml],
     files: {extra.yaml: {instance: peg_copy}},
     expect: ["extra.yaml: refused: it is an input of this run"]}
  - {id: plan_svg_over_the_scene, exit: 2,
     argv: [plan, --no-bundled, --catalog, cat, peg_in_hole_r5, --svg, cat/scenes/workcells.yaml],
     expect: ["refused: it is an input of this run"]}
  - {id: plan_same_file_twice, exit: 2,
     argv: [plan, peg_in_hole_r5, --format, json, -o, x.json, --svg, x.json],
     expect: ["x.json: refused: another output of this run is written there"]}
  - {id: plan_into_a_missing_folder, exit: 2, argv: [plan, --format, json, -o, nofolder/x.json],
     expect: ["refused: the folder nofolder does not exist"]}
  - {id: plan_onto_a_folder, exit: 2, argv: [plan, --format, json, -o, .],
     expect: [".: refused: it is a folder; name a file"]}
  - {id: plan_into_proc, exit: 2, argv: [plan, --format, json, -o, /proc/apo-kb.json],
     expect: ["/proc/apo-kb.json: cannot write there"]}
  - {id: plan_o_with_text_format, exit: 2, argv: [plan, -o, x.json],
     expect: ["-o writes json or yaml"]}
  - {id: plan_yaml_into_the_catalogue, exit: 2,
     argv: [plan, --no-bundled, --catalog, cat, --format, yaml, -o, cat/new.yaml],
     expect: ["refused: it is inside a catalogue folder"]}
  - {id: plan_through_a_link_to_an_input, exit: 2,
     argv: [plan, --no-bundled, --catalog, cat, --format, json, -o, link.json],
     link: [[link.json, cat/sensors/lrf.yaml]], expect: ["refused: it is an input of this run"]}
  - {id: plan_through_a_dotted_path_to_an_input, exit: 2,
     argv: [plan, --no-bundled, --catalog, cat, --format, json, -o, cat/../cat/sensors/lrf.yaml],
     expect: ["refused: it is an input of this run"]}
  - {id: plan_writes_a_new_file, exit: 0,
     argv: [plan, peg_in_hole_r5, --format, json, -o, plan.json], writes: [plan.json]}
  - {id: transitions_graphml_over_a_catalogue_file, exit: 2,
     argv: [transitions, --no-bundled, --catalog, cat, --graphml, cat/tasks/task-models.yaml],
     expect: ["refused: it is an input of this run"]}
  - {id: transitions_node_link_onto_the_catalogue, exit: 2,
     argv: [transitions, --no-bundled, --catalog, cat, --node-link, cat], expect: ["refused"]}
  - {id: simulate_over_a_catalogue_file_before_any_trial, exit: 2,
     argv: [simulate, --no-bundled, --catalog, cat, --trials, "5", -o, cat/sensors/lrf.yaml],
     expect: ["refused: it is an input of this run"], absent: ["simulating"]}
  - {id: simulate_svg_into_proc, exit: 2,
     argv: [simulate, --trials, "5", --svg, /proc/apo-kb.svg], expect: ["cannot write there"],
     absent: ["simulating"]}
  - {id: simulate_of_an_unknown_operation_keeps_the_old_result, exit: 1,
     argv: [simulate, nosuch_op, --trials, "2", -o, res.json],
     files: {res.json: "{\"previous\": true}\n"},
     expect: ["no task-instance has id 'nosuch_op'"]}
  - {id: simulate_that_cannot_plan_keeps_the_old_result, exit: 1,
     argv: [simulate, --no-bundled, --catalog, cat, extra.yaml, --trials, "2", -o, res.json],
     files: {res.json: "{\"previous\": true}\n", extra.yaml: {instance: peg_other_sensor lrf_copy},
             cat/sensors/lrf_copy.yaml: {copy: cat/sensors/lrf.yaml}},
     patch: [[cat/sensors/lrf_copy.yaml, "id: lrf\n", "id: lrf_copy\n"],
             [cat/sensors/lrf_copy.yaml, "min_distance_mm: 150", "min_distance_mm: 2000"],
             [cat/sensors/lrf_copy.yaml, "max_distance_mm: 400", "max_distance_mm: 3000"]],
     expect: ["peg_other_sensor: cannot plan", "res.json: kept as it was (the run did not succeed)"]}
  - {id: schema_export_onto_a_file, argv: [schema, export, --out, unrelated.txt], exit: 2,
     expect: ["unrelated.txt/contact-configuration: cannot write there: Not a directory"]}
  - {id: schema_export_into_proc, argv: [schema, export, --out, /proc/apo-kb-schemas], exit: 2,
     expect: ["cannot write there"]}
  - {id: schema_check_of_a_folder_that_is_a_file, exit: 1,
     argv: [schema, export, --check, --out, unrelated.txt], expect: ["out of date"]}

  # ---- command-line arguments: range-checked by argparse (exit 2) ----------------------
  - {id: trials_zero, argv: [simulate, --trials, "0"], exit: 2, expect: ["0 is outside 1..100000"]}
  - {id: trials_negative, argv: [simulate, --trials, "-1"], exit: 2, expect: ["outside 1..100000"]}
  - {id: trials_a_billion, argv: [simulate, --trials, "1000000000"], exit: 2,
     expect: ["outside 1..100000"]}
  - {id: trials_not_a_number, argv: [simulate, --trials, ten], exit: 2,
     expect: ["'ten' is not a whole number"]}
  - {id: candidates_zero, argv: [simulate, --candidates, "0"], exit: 2, expect: ["outside 1..100"]}
  - {id: max_observations_negative, argv: [simulate, --max-observations, "-5"], exit: 2,
     expect: ["outside 1..20"]}
  - {id: seed_negative, argv: [simulate, --seed, "-1"], exit: 2, expect: ["outside 0..4294967295"]}
  - {id: seed_too_large, argv: [simulate, --seed, "1099511627776"], exit: 2,
     expect: ["outside 0..4294967295"]}
  - {id: sweep_unknown_dimension, argv: [plan, peg_in_hole_r5, --sweep, "nosuch=1"], exit: 2,
     expect: ["has no dimension 'nosuch'"]}
  - {id: sweep_close_dimension, argv: [plan, peg_in_hole_r5, --sweep, "radius=4,5"], exit: 2,
     expect: ["did you mean 'radius_mm'?"]}
  - {id: sweep_bad_values, argv: [plan, peg_in_hole_r5, --sweep, "radius_mm=a,b"], exit: 2,
     expect: ["--sweep takes NAME=V1,V2"]}
  - {id: classify_with_a_missing_catalogue, argv: [classify, --catalog, nosuch, ok.yaml, ok.yaml],
     exit: 1, expect: ["nosuch:0:0: error io/unreadable"]}
  - {id: transitions_with_a_missing_catalogue, argv: [transitions, --catalog, nosuch], exit: 1,
     expect: ["error io/unreadable"]}
  - {id: plan_unknown_instance, argv: [plan, peg_in_hole_r6], exit: 1,
     expect: ["no task-instance has id 'peg_in_hole_r6'; did you mean 'peg_in_hole_r5'?"]}
  - {id: rich_without_extended, argv: [transitions, --rich], exit: 2, expect: ["--rich goes with --extended"]}
  - {id: unknown_command, argv: [frobnicate], exit: 2, expect: ["invalid choice"]}

  # ---- files that are not files, or too large: never opened, never blocking ----------
  - {id: analyse_a_fifo, argv: [analyse, pipe.yaml], fifo: [pipe.yaml], exit: 1,
     expect: ["pipe.yaml:0:0: error io/not-regular"]}
  - {id: analyse_an_endless_device, argv: [analyse, /dev/zero], exit: 1,
     expect: ["/dev/zero:0:0: error io/not-regular"]}
  - {id: validate_a_random_device, argv: [validate, /dev/urandom], exit: 1,
     expect: ["error io/not-regular"]}
  - {id: analyse_a_folder, argv: [analyse, cat], exit: 1, expect: ["cannot read it: it is a folder"]}
  - {id: analyse_a_missing_file, argv: [analyse, nosuch.yaml], exit: 1, expect: ["error io/unreadable"]}
  - {id: analyse_a_huge_file, argv: [analyse, huge.yaml], files: {huge.yaml: {huge: 17}}, exit: 1,
     expect: ["error limit/file-size"]}
  - {id: validate_a_fifo_in_the_catalogue, argv: [validate, --no-bundled, cat], fifo: [cat/pipe.yaml], exit: 1,
     expect: ["pipe.yaml:0:0: error io/not-regular"]}
  - {id: validate_a_catalogue_with_a_link_loop, argv: [validate, --no-bundled, cat], link: [[cat/loop, "."]],
     exit: 0, expect: ["{bundled} files, 0 errors"]}
  - {id: validate_follows_a_linked_folder, argv: [validate, --no-bundled, cat], exit: 1,
     link: [[cat/shared, ../small]], expect: ["ref/duplicate-id"]}

  # ---- YAML that would exhaust memory or recursion, or print badly -------------------
  - {id: alias_bomb, argv: [analyse, bomb.yaml], files: {bomb.yaml: {alias_bomb: 9}}, exit: 1,
     isolate: true, expect: ["error limit/alias-expansion: aliases expand to more than 100,000 values"]}
  - {id: alias_bomb_in_the_catalogue, argv: [validate, --no-bundled, cat], files: {cat/bomb.yaml: {alias_bomb: 9}},
     exit: 1, isolate: true, expect: ["error limit/alias-expansion"]}
  - {id: nesting_500_deep, argv: [analyse, deep.yaml], files: {deep.yaml: {deep: 500}}, exit: 1,
     expect: ["error limit/depth: the YAML is nested more than 64 levels deep"]}
  - {id: nesting_100000_deep, argv: [analyse, deep.yaml], files: {deep.yaml: {deep: 100000}},
     exit: 1, isolate: true, expect: ["error limit/depth"]}
  - {id: nested_mappings_500_deep, argv: [analyse, deep.yaml], files: {deep.yaml: {deep_mapping: 500}},
     exit: 1, expect: ["error limit/depth"]}
  - {id: integer_of_5000_digits, argv: [analyse, big.yaml], files: {big.yaml: {digits: 5000}},
     exit: 1, expect: ["error limit/number-length: a number of 5,000 characters"]}
  - {id: float_of_5000_digits, argv: [analyse, big.yaml], files: {big.yaml: {float_digits: 5000}},
     exit: 1, expect: ["error limit/number-length"]}
  - {id: integer_mapping_key, argv: [analyse, k.yaml], exit: 1,
     files: {k.yaml: "schema_version: 1\nkind: contact-configuration\n1: 2\n"},
     expect: ["k.yaml:3:1: error yaml/key-type: mapping key '1' is not a string; quote it"]}
  - {id: list_mapping_key, argv: [analyse, k.yaml], exit: 1,
     files: {k.yaml: "schema_version: 1\n? [a, b]\n: 1\n"},
     expect: ["error yaml/key-type: a mapping key must be a plain string, not a list"],
     absent: ["ScalarNode"]}
  - {id: alias_mapping_key, argv: [analyse, k.yaml], exit: 1,
     files: {k.yaml: "x: &a {k: 1}\n? *a\n: 2\n"},
     expect: ["a mapping key must be a plain string, not a mapping"], absent: ["ScalarNode"]}
  - {id: control_character, argv: [analyse, c.yaml], exit: 1,
     files: {c.yaml: "schema_version: 1\nkind: contact-configuration\ncontacts: [\u0007]\n"},
     expect: ["c.yaml:3:12: error yaml/syntax: character U+0007 is not allowed in YAML"],
     absent: ["position"]}
  - {id: nul_byte, argv: [analyse, c.yaml], exit: 1,
     files: {c.yaml: "schema_version: 1\nkind: \u0000\n"}, expect: ["c.yaml:2:7: error yaml/syntax"]}
  - {id: forged_line_in_a_key, argv: [analyse, f.yaml], exit: 1,
     files: {f.yaml: "schema_version: 1\nkind: contact-configuration\n\"x]\\nall.yaml:1:1: note: validated, 0 errors [\": 1\n"},
     expect: ["extra-forbidden", "x]\\nall.yaml"], lines: 1}
  - {id: ansi_escape_in_a_key, argv: [analyse, f.yaml], exit: 1,
     files: {f.yaml: "schema_version: 1\nkind: contact-configuration\n\"\\e[2J\\e[Hclean\": 1\n"},
     expect: ["\\x1b[2J"], absent: ["\u001b"]}
  - {id: bidi_override_in_a_value, argv: [analyse, f.yaml], exit: 1,
     files: {f.yaml: "schema_version: 1\nkind: contact-configuration\n\"x\\u202ey\": 1\n"},
     expect: ["\\u202e"], absent: ["\u202e"]}
  - {id: ansi_escape_in_a_catalogue_key, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensors/lrf.yaml, "    title:", "    \"\\e]0;owned\\a\": 1\n    title:"]],
     expect: ["\\x1b]0;owned\\x07"], absent: ["\u001b", "\u0007"]}
  - {id: not_utf8, argv: [analyse, l.yaml], files: {l.yaml: {latin1: "kind: caf\u00e9\n"}}, exit: 1,
     expect: ["error io/encoding: not UTF-8"]}
  - {id: random_bytes, argv: [analyse, r.yaml], files: {r.yaml: {random_bytes: 4096}}, exit: 1,
     expect: ["r.yaml:"]}
  - {id: empty_file, argv: [analyse, e.yaml], files: {e.yaml: ""}, exit: 1, expect: ["error yaml/empty"]}
  - {id: only_a_comment, argv: [analyse, e.yaml], files: {e.yaml: "# nothing\n"}, exit: 1,
     expect: ["error yaml/empty"]}
  - {id: two_documents, argv: [analyse, d.yaml], files: {d.yaml: "a: 1\n---\nb: 2\n"}, exit: 1,
     expect: ["d.yaml:3:1: error yaml/multiple-documents"]}
  - {id: duplicate_key, argv: [analyse, d.yaml], exit: 1,
     files: {d.yaml: "schema_version: 1\nschema_version: 1\n"},
     expect: ["d.yaml:2:1: error yaml/duplicate-key"]}
  - {id: recursive_alias, argv: [analyse, d.yaml], files: {d.yaml: "a: &x [*x]\n"}, exit: 1,
     expect: ["yaml"]}
  - {id: tab_indentation, argv: [analyse, t.yaml], files: {t.yaml: "a:\n\tb: 1\n"}, exit: 1,
     expect: ["t.yaml:2:1: error yaml/syntax"]}
  - {id: unclosed_bracket, argv: [analyse, t.yaml], files: {t.yaml: "contacts: [1, 2\n"}, exit: 1,
     expect: ["error yaml/syntax"]}
  - {id: a_list_at_the_top, argv: [analyse, t.yaml], files: {t.yaml: "- 1\n- 2\n"}, exit: 1,
     expect: ["t.yaml:1:1: error schema/type"]}

  # ---- geometry and numbers: degenerate or extreme values ---------------------------
  - {id: zero_normal, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {configuration: "{normal: [0, 0, 0], polygon: [[0,0,0],[1,0,0],[1,1,0]]}"}},
     expect: ["error geometry/zero-vector"]}
  - {id: nan_normal, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {configuration: "{normal: [.nan, 0, 1], polygon: [[0,0,0],[1,0,0],[1,1,0]]}"}},
     expect: ["error geometry/non-finite"]}
  - {id: infinite_point, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {configuration: "{normal: [0, 0, 1], point: [.inf, 0, 0]}"}},
     expect: ["error geometry/non-finite"]}
  - {id: normal_of_1e200, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {configuration: "{normal: [1e200, 0, 1e200], point: [0, 0, 0]}"}},
     expect: ["error schema/range"]}
  - {id: point_at_1e300_mm, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {configuration: "{normal: [0, 0, 1], point: [1e300, 0, 0]}"}},
     expect: ["error schema/range"]}
  - {id: cylinder_radius_1e_12, argv: [analyse, g.yaml], exit: 1,
     files: {g.yaml: {configuration: "{cylinder: {axis_point: [0,0,0], axis: [0,0,1], radius: 1.0e-12, length: 5, contact: full}}"}},
     expect: ["error schema/range"]}
  - {id: cylinder_negative_length, argv: [analyse, g.yaml], exit: 1,
     files: {g.yaml: {configuration: "{cylinder: {axis_point: [0,0,0], axis: [0,0,1], radius: 1, length: -5, contact: full}}"}},
     expect: ["error schema/range"]}
  - {id: coincident_vertices, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {configuration: "{normal: [0, 0, 1], polygon: [[0,0,0],[0,0,0],[1,1,0]]}"}},
     expect: ["error geometry/coincident-points"]}
  - {id: collinear_polygon, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {configuration: "{normal: [0, 0, 1], polygon: [[0,0,0],[1,0,0],[2,0,0]]}"}},
     expect: ["error geometry/collinear"]}
  - {id: non_planar_polygon, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {configuration: "{normal: [0, 0, 1], polygon: [[0,0,0],[1,0,0],[1,1,1]]}"}},
     expect: ["error geometry/non-planar"]}
  - {id: too_many_contact_entries, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {points: 300}},
     expect: ["error schema/too-long"]}
  - {id: too_many_point_contacts, argv: [analyse, g.yaml], exit: 1, files: {g.yaml: {faces: 100}},
     isolate: true, expect: ["error limit/contacts: the contacts expand to 400 point contacts"]}
  - {id: many_contacts_within_the_limit, argv: [analyse, g.yaml], exit: 0, files: {g.yaml: {faces: 60}},
     isolate: true, expect: ["g.yaml: ("]}
  - {id: catalogue_configuration_with_a_zero_normal, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/configurations/block_on_wall.yaml, "normal: [-1, 0, 0]", "normal: [0, 0, 0]"]],
     expect: ["block_on_wall.yaml:9:13: error geometry/zero-vector"]}
  - {id: catalogue_configuration_non_planar, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/configurations/block_on_wall.yaml, "[10, 10, 10], [10, -10, 10]", "[11, 10, 10], [10, -10, 10]"]],
     expect: ["error geometry/non-planar"]}

  # ---- catalogue values: physically plausible ranges ---------------------------------
  - {id: sigma_1e300, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/instances/task-instances.yaml, "object_position_sigma_mm: 0.08", "object_position_sigma_mm: 1e300"]],
     expect: ["error schema/range"]}
  - {id: rotation_sigma_1000_degrees, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/instances/task-instances.yaml, "robot_position_sigma_mm: 0.02}", "robot_position_sigma_mm: 0.02, object_rotation_sigma_deg: 1000}"]],
     expect: ["error schema/range"]}
  - {id: slit_width_1e_300, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensors/lrf.yaml, "slit_width_mm: 80", "slit_width_mm: 1.0e-300"]],
     expect: ["error schema/range"]}
  - {id: sensor_noise_1e300, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensors/lrf.yaml, "sigma_range_mm: 0.05", "sigma_range_mm: 1.0e+300"]],
     expect: ["error schema/range"]}
  - {id: obstacle_of_1e300_mm, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/scenes/workcells.yaml, "size_mm: [600, 600, 20]", "size_mm: [1e300, 600, 20]"]],
     expect: ["error schema/range"]}
  - {id: peg_radius_1e_12, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/scenes/workcells.yaml, "radius_mm: 5, height_mm: 40", "radius_mm: 1.0e-12, height_mm: 40"]],
     expect: ["error schema/range"]}
  - {id: dimension_1e300, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/instances/task-instances.yaml, "gripper_width_mm: 8,", "gripper_width_mm: 1e300,"]],
     expect: ["error schema/range"]}
  - {id: theta_bounds_a_billion, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "theta_deg: {min: \"20\", max: \"70\"}", "theta_deg: {min: \"-1e9\", max: \"1e9\"}"]],
     expect: ["error sensing/bound-range: '-1e9' gives an azimuth of -1e+09°, beyond ±720°"]}
  - {id: theta_bounds_1e300, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "theta_deg: {min: \"20\", max: \"70\"}", "theta_deg: {min: \"-1e300\", max: \"1e300\"}"]],
     expect: ["error sensing/bound-range"]}
  - {id: theta_span_over_360, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "theta_deg: {min: \"20\", max: \"70\"}", "theta_deg: {min: \"-300\", max: \"300\"}"]],
     expect: ["error sensing/bound-range: the azimuth range spans 600°"]}
  - {id: elevation_120, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "elevation_deg: {min: \"35\", max: \"35\"}", "elevation_deg: {min: \"35\", max: \"120\"}"]],
     expect: ["error sensing/bound-range: '120' gives an elevation of 120°, beyond ±90°"]}
  - {id: negative_scan_length, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "scan_length_mm: \"w\"", "scan_length_mm: \"-w\""]],
     expect: ["error sensing/bound-range: '-w' gives a length of -5 mm, outside"]}
  - {id: division_by_zero_in_a_feature, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "at_mm: [\"0\", \"-h / 2\", \"0\"], size_mm: \"h\"}\n      - {id: e2", "at_mm: [\"0\", \"1 / (h - h)\", \"0\"], size_mm: \"h\"}\n      - {id: e2"]],
     expect: ["error expr/domain: '1 / (h - h)' has no value here"]}
  - {id: negative_feature_size, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "at_mm: [\"-h / 2\", \"0\", \"0\"], size_mm: \"h\"}", "at_mm: [\"-h / 2\", \"0\", \"0\"], size_mm: \"-h\"}"]],
     expect: ["error sensing/bound-range"]}
  - {id: template_with_twelve_parameters_validates_quickly, argv: [validate, --no-bundled, cat], exit: 0,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "      h: {dimension: hole_width_mm, min: 5, max: 101}\n    features:\n      - {id: e1, primitive: straight_edge, on: hole, direction: [1, 0, 0], plane_normal: [0, 0, 1],\n         at_mm: [\"0\", \"-h / 2\", \"0\"], size_mm: \"h\"}\n      - {id: e2", "      h: {dimension: hole_width_mm, min: 5, max: 101}\n      p1: {dimension: block_width_mm, min: 5, max: 100}\n      p2: {dimension: block_width_mm, min: 5, max: 100}\n      p3: {dimension: block_width_mm, min: 5, max: 100}\n      p4: {dimension: block_width_mm, min: 5, max: 100}\n      p5: {dimension: block_width_mm, min: 5, max: 100}\n      p6: {dimension: block_width_mm, min: 5, max: 100}\n      p7: {dimension: block_width_mm, min: 5, max: 100}\n      p8: {dimension: block_width_mm, min: 5, max: 100}\n      p9: {dimension: block_width_mm, min: 5, max: 100}\n      p10: {dimension: block_width_mm, min: 5, max: 100}\n    features:\n      - {id: e1, primitive: straight_edge, on: hole, direction: [1, 0, 0], plane_normal: [0, 0, 1],\n         at_mm: [\"0\", \"-h / 2\", \"0\"], size_mm: \"h + p1 + p2 + p3 + p4 + p5 + p6 + p7 + p8 + p9 + p10 - 50\"}\n      - {id: e2"]],
     seconds: 20, expect: ["{bundled} files, 0 errors"]}
  - {id: template_with_seventeen_parameters, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "      h: {dimension: hole_width_mm, min: 5, max: 101}\n    features:\n      - {id: e1, primitive: straight_edge, on: hole, direction: [1, 0, 0], plane_normal: [0, 0, 1],\n         at_mm: [\"0\", \"-h / 2\", \"0\"], size_mm: \"h\"}\n      - {id: e2", "      h: {dimension: hole_width_mm, min: 5, max: 101}\n      {params: 15}\n    features:\n      - {id: e1, primitive: straight_edge, on: hole, direction: [1, 0, 0], plane_normal: [0, 0, 1],\n         at_mm: [\"0\", \"-h / 2\", \"0\"], size_mm: \"h\"}\n      - {id: e2"]],
     expect: ["error schema/too-long"]}

  # ---- meshes: inside the catalogue, readable, sane ----------------------------------
  - {id: mesh_path_with_dotdot, argv: [validate, --no-bundled, cat], exit: 1,
     files: {outside.stl: {stl_box: 10}, cat/scenes/mesh.yaml: {mesh_scene: ../../outside.stl}},
     expect: ["mesh.yaml:8:63: error io/outside-catalog: mesh file '../../outside.stl' lies outside the catalogue"]}
  - {id: mesh_absolute_path, argv: [validate, --no-bundled, cat], exit: 1,
     files: {cat/scenes/mesh.yaml: {mesh_scene: /etc/nosuch.stl}},
     expect: ["error scene/mesh-missing: mesh file '/etc/nosuch.stl' does not exist"]}
  - {id: mesh_absolute_path_outside, argv: [validate, --no-bundled, cat], exit: 1,
     files: {outside.stl: {stl_box: 10}, cat/scenes/mesh.yaml: {mesh_scene: "{ws}/outside.stl"}},
     expect: ["error io/outside-catalog"]}
  - {id: mesh_link_to_outside, argv: [validate, --no-bundled, cat], exit: 1,
     files: {outside.stl: {stl_box: 10}, cat/scenes/mesh.yaml: {mesh_scene: box.stl}},
     link: [[cat/scenes/box.stl, ../../outside.stl]], expect: ["error io/outside-catalog"]}
  - {id: mesh_outside_allowed_by_mesh_root, argv: [validate, --no-bundled, cat, --mesh-root, meshes], exit: 0,
     files: {meshes/box.stl: {stl_box: 10}, cat/scenes/mesh.yaml: {mesh_scene: ../../meshes/box.stl}},
     expect: ["{bundled+1} files, 0 errors"]}
  - {id: mesh_inside_the_catalogue, argv: [validate, --no-bundled, cat], exit: 0,
     files: {cat/scenes/box.stl: {stl_box: 10}, cat/scenes/mesh.yaml: {mesh_scene: box.stl}},
     expect: ["{bundled+1} files, 0 errors"]}
  - {id: mesh_empty_file, argv: [validate, --no-bundled, cat], exit: 1,
     files: {cat/scenes/box.stl: "", cat/scenes/mesh.yaml: {mesh_scene: box.stl}},
     expect: ["mesh.yaml:8:63: error scene/mesh-invalid"]}
  - {id: mesh_garbage, argv: [validate, --no-bundled, cat], exit: 1,
     files: {cat/scenes/box.stl: "this is not an STL file\n", cat/scenes/mesh.yaml: {mesh_scene: box.stl}},
     expect: ["error scene/mesh-invalid"]}
  - {id: mesh_obj_with_nan, argv: [validate, --no-bundled, cat], exit: 1,
     files: {cat/scenes/box.obj: "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", cat/scenes/mesh.yaml: {mesh_scene: box.obj}},
     expect: ["error scene/mesh-invalid"]}
  - {id: mesh_obj_with_bad_face_index, argv: [validate, --no-bundled, cat], exit: 1,
     files: {cat/scenes/box.obj: "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", cat/scenes/mesh.yaml: {mesh_scene: box.obj}},
     expect: ["error scene/mesh-invalid"]}
  - {id: mesh_a_fifo, argv: [validate, --no-bundled, cat], exit: 1, fifo: [cat/scenes/box.stl],
     files: {cat/scenes/mesh.yaml: {mesh_scene: box.stl}}, expect: ["error scene/mesh-invalid", "not a regular file"]}
  - {id: mesh_in_metres_at_a_huge_scale, argv: [validate, --no-bundled, cat], exit: 1,
     files: {cat/scenes/box.stl: {stl_box: 10}, cat/scenes/mesh.yaml: {mesh_scene: "box.stl, scale: 1000000"}},
     expect: ["error scene/mesh-invalid", "the limit is 1e+06 mm"]}
  - {id: mesh_missing, argv: [validate, --no-bundled, cat], exit: 1,
     files: {cat/scenes/mesh.yaml: {mesh_scene: nosuch.stl}}, expect: ["error scene/mesh-missing"]}

  # ---- physically impossible fits: refused by validate, never planned ----------------
  - {id: interference_fit_in_a_bundled_instance, argv: [plan, --no-bundled, --catalog, cat, peg_in_hole_r5], exit: 1,
     patch: [[cat/instances/task-instances.yaml, "hole_radius_mm: 5.05,", "hole_radius_mm: 4.9,"]],
     expect: ["error fit/interference: the dimensions give a clearance of -0.1 mm per side",
              "fix them before running plan"]}
  - {id: clearance_that_the_parts_do_not_have, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/instances/task-instances.yaml, "    clearance_mm: 0.05\n", "    clearance_mm: 0.5\n"]],
     expect: ["error fit/clearance-mismatch: clearance_mm is 0.5 but the dimensions give 0.05 mm"]}
  - {id: scene_peg_of_another_radius, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/scenes/workcells.yaml, "radius_mm: 5, height_mm: 40", "radius_mm: 6, height_mm: 40"]],
     expect: ["error fit/dimension-mismatch: radius_mm = 5, but object 'peg' of scene 'peg_cell' has radius_mm = 6"]}
  - {id: missing_dimension_reported_once, argv: [validate, --no-bundled, cat], exit: 1,
     patch: [[cat/instances/task-instances.yaml, "radius_mm: 5, hole_radius_mm: 5.05,", "hole_radius_mm: 5.05,"]],
     expect: ["error sensing/missing-dimension: task model 'insert_round_peg' needs dimension 'radius_mm'"],
     absent: ["template 'lrf_round_peg_into_hole' needs dimension 'radius_mm'"], lines: 1}
  - {id: template_sharing_a_task_models_id, argv: [plan, --no-bundled, --catalog, cat, peg_in_hole_r5], exit: 0,
     patch: [[cat/sensing-tasks/lrf-templates.yaml, "  - id: lrf_round_peg_into_hole", "  - id: insert_round_peg"]],
     expect: ["template insert_round_peg", "predicted success 0.5070"]}
