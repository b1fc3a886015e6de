# Scenario S3: partial thruster failure; CASES.md [paper-s3].
id: paper-s3
version: 1
title: 'Scenario S3: partial thruster failure'
description: 'W0 with ROV1 at 100 %, thrusters 2 and 5 faulty: 4-DOF control is kept, so ROV1 still inspects.'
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
- id: ROV1
  position: [2, 4, -1]
  battery: 100
  faulty_thrusters: [2, 5]
- id: ROV2
  position: [25, 10, -2]
  battery: 100
