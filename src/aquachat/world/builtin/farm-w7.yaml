# Farm world W7: seven cages, three ROVs (one low on battery, one without 4-DOF control).
# Built for the interpreter's paraphrase corpus (tests/data/interpret_corpus/); irregular cage
# positions so that "the N cages nearest to ..." has no ties.
id: farm-w7
version: 1
title: Farm world W7 (7 cages, 3 ROVs)
description: >-
  Seven 5 m cages in two rows, cage_7 deep (net bottom -12 m); two docking stations. ROV1 healthy at
  100 %, ROV2 healthy but at 20 % (must recharge before its first inspection), ROV3 at 90 % with
  thrusters 2, 4 and 5 failed (no 4-DOF control: it must dock at once).
instruction: Inspect all fish nets.
cages:
- {id: cage_1, x: 0, y: 0}
- {id: cage_2, x: 18, y: 2}
- {id: cage_3, x: 37, y: -3}
- {id: cage_4, x: 55, y: 1}
- {id: cage_5, x: 5, y: 24}
- {id: cage_6, x: 26, y: 27}
- {id: cage_7, x: 47, y: 22, net_bottom: -12}
docking_stations:
- {id: docking_station_1, x: -10, y: 10}
- {id: docking_station_2, x: 62, y: 14}
rovs:
- id: ROV1
  position: [-6, 8, -1]
  battery: 100
- id: ROV2
  position: [58, 10, -1]
  battery: 20
- id: ROV3
  position: [30, 12, -2]
  battery: 90
  faulty_thrusters: [2, 4, 5]
