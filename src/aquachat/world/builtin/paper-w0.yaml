# World W0 of the paper (Fig. "prompt"); CASES.md [paper-w0].
id: paper-w0
version: 1
title: Paper world W0
description: >-
  Five 5 m cages (net 0 to -5 m), two docking stations; ROV1 at 40 % with thruster 1 faulty,
  ROV2 at 100 % healthy. The prompt cases 1, 2, 3 and 5 run here.
instruction: Inspect all fish nets.
cages:
  - {id: cage_1, x: 0, y: 0}
  - {id: cage_2, x: 20, y: 20}
  - {id: cage_3, x: 20, y: -20}
  - {id: cage_4, x: -20, y: 20}
  - {id: cage_5, x: -20, y: -20}
docking_stations:
  - {id: docking_station_1, x: 10, y: 0}
  - {id: docking_station_2, x: 25, y: 25}
rovs:
  - {id: ROV1, position: [2, 4, -1], battery: 40, faulty_thrusters: [1]}
  - {id: ROV2, position: [25, 10, -2], battery: 100}
