# Final-plan execution world; CASES.md [paper-final].
id: paper-final
version: 1
title: Final-plan execution world
description: ROV1 healthy at 100 %, ROV2 at 100 % with thrusters 2 and 5 disabled (paper Fig. plan_3d).
instruction: ROV1 inspects cage 5, cage 4 and cage 1 in this order, ROV2 inspects cage 2 then cage 3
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
- id: ROV1
  position: [2, 4, -1]
  battery: 100
- id: ROV2
  position: [25, 10, -2]
  battery: 100
  faulty_thrusters: [2, 5]
