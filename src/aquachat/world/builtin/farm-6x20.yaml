# Farm world 6x20: twenty cages, six ROVs, three docking stations (issue 14: fleet scale).
# A regular 5 x 4 grid of 5 m pens, 20 m between centres (a 10 m lane between the 11 m inspection
# circles); stations on a barge south-west, one south-east and one on the north feed platform,
# two ROVs starting beside each, 10 m apart.
id: farm-6x20
version: 1
title: Farm world 6x20 (20 cages, 6 ROVs)
description: >-
  Twenty 5 m cages (net 0 to -5 m) on a 5 x 4 grid with 20 m between centres; three docking
  stations outside the farm (two south, one north). Six healthy ROVs, two beside each station,
  batteries 80-100 %: 20 inspections need more than one charge of the fleet (3 per charge), so
  some ROVs recharge on the way.
instruction: Inspect all fish nets.
cages:
- {id: cage_1, x: 0, y: 0}
- {id: cage_2, x: 20, y: 0}
- {id: cage_3, x: 40, y: 0}
- {id: cage_4, x: 60, y: 0}
- {id: cage_5, x: 80, y: 0}
- {id: cage_6, x: 0, y: 20}
- {id: cage_7, x: 20, y: 20}
- {id: cage_8, x: 40, y: 20}
- {id: cage_9, x: 60, y: 20}
- {id: cage_10, x: 80, y: 20}
- {id: cage_11, x: 0, y: 40}
- {id: cage_12, x: 20, y: 40}
- {id: cage_13, x: 40, y: 40}
- {id: cage_14, x: 60, y: 40}
- {id: cage_15, x: 80, y: 40}
- {id: cage_16, x: 0, y: 60}
- {id: cage_17, x: 20, y: 60}
- {id: cage_18, x: 40, y: 60}
- {id: cage_19, x: 60, y: 60}
- {id: cage_20, x: 80, y: 60}
docking_stations:
- {id: docking_station_1, x: 10, y: -16}
- {id: docking_station_2, x: 70, y: -16}
- {id: docking_station_3, x: 40, y: 76}
rovs:
- {id: ROV1, position: [5, -12, -1], battery: 100}
- {id: ROV2, position: [15, -12, -1], battery: 90}
- {id: ROV3, position: [65, -12, -1], battery: 100}
- {id: ROV4, position: [75, -12, -1], battery: 80}
- {id: ROV5, position: [35, 72, -1], battery: 100}
- {id: ROV6, position: [45, 72, -1], battery: 95}
