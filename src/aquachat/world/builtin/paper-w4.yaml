# Paper world W4 (deep cages, ROV2 vertical thruster failed); CASES.md [paper-w4].
id: paper-w4
version: 1
title: Paper world W4 (deep cages, ROV2 vertical thruster failed)
description: W0, but ROV2 has thruster 5 (vertical) faulty, and cage_4 and cage_5 are deep (net bottom
  at -10 m). Prompt case 4.
instruction: If ROV2 has a failed vertical thruster, skip deep cages and assign accordingly
cages:
- {id: cage_1, x: 0, y: 0}
- {id: cage_2, x: 20, y: 20}
- {id: cage_3, x: 20, y: -20}
- {id: cage_4, x: -20, y: 20, net_bottom: -10}
- {id: cage_5, x: -20, y: -20, net_bottom: -10}
docking_stations:
- {id: docking_station_1, x: 10, y: 0}
- {id: docking_station_2, x: 25, y: 25}
rovs:
- id: ROV1
  position: [2, 4, -1]
  battery: 40
  faulty_thrusters: [1]
- id: ROV2
  position: [25, 10, -2]
  battery: 100
  faulty_thrusters: [5]
