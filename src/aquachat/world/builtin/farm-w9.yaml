# Farm world W9: nine cages, four ROVs (one with a failed vertical thruster, one low on battery,
# one without 4-DOF control). Built for the interpreter's paraphrase corpus
# (tests/data/interpret_corpus/); irregular positions so that "nearest" has no ties.
id: farm-w9
version: 1
title: Farm world W9 (9 cages, 4 ROVs)
description: >-
  Nine 5 m cages in a 3 x 3 grid, the north row (cage_7, cage_8, cage_9) deep (net bottom -10 m);
  three docking stations. ROV1 healthy at 100 %, ROV2 at 100 % with thruster 5 (vertical) failed,
  ROV3 healthy at 15 %, ROV4 at 80 % with both vertical thrusters (5, 6) failed (no heave: it must
  dock at once).
instruction: Inspect all fish nets.
cages:
- {id: cage_1, x: 0, y: 0}
- {id: cage_2, x: 22, y: 1}
- {id: cage_3, x: 45, y: -2}
- {id: cage_4, x: 1, y: 21}
- {id: cage_5, x: 23, y: 24}
- {id: cage_6, x: 46, y: 20}
- {id: cage_7, x: -2, y: 44, net_bottom: -10}
- {id: cage_8, x: 21, y: 46, net_bottom: -10}
- {id: cage_9, x: 44, y: 43, net_bottom: -10}
docking_stations:
- {id: docking_station_1, x: -12, y: 0}
- {id: docking_station_2, x: 56, y: 22}
- {id: docking_station_3, x: 22, y: 56}
rovs:
- id: ROV1
  position: [-8, 3, -1]
  battery: 100
- id: ROV2
  position: [52, 10, -1]
  battery: 100
  faulty_thrusters: [5]
- id: ROV3
  position: [10, 35, -2]
  battery: 15
- id: ROV4
  position: [34, 52, -1]
  battery: 80
  faulty_thrusters: [5, 6]
