# farm-w9: nine cages in a 3 x 3 grid, cage_7, cage_8, cage_9 deep (-10 m). ROV1 (-8, 3) healthy
# at 100 %; ROV2 (52, 10) at 100 % with thruster 5 (vertical) failed (4-DOF kept); ROV3 (10, 35)
# healthy at 15 %; ROV4 (34, 52) with both vertical thrusters (5, 6) failed: no 4-DOF control.
# Nearest cages: ROV1 1, 4, 2, 5, 7, 8, 3, 6, 9; ROV2 6, 3, 2, 5, 9, 8, 4, 1, 7;
# ROV3 7, 8, 4, 5, 9, 2, 1, 6, 3; docking_station_1 (-12, 0) 1, 4, 2, 5, 7, ...;
# docking_station_2 (56, 22) 6, 9, 3, 5, 2, ...; docking_station_3 (22, 56) 8, 9, 7, 5, 4, ...
world: farm-w9
cases:
- text: Inspect all fish nets.
  tags: []
  intent: {}
- text: Inspect all nine cages with ROV1, ROV2 and ROV3.
  tags: [number_word, idle]
  intent: {idle_rovs: [ROV4]}
- text: Use every ROV except ROV4.
  tags: [idle, exception_after]
  intent: {idle_rovs: [ROV4]}
- text: Use all four ROVs to inspect every net.
  tags: [incapable, number_word]
  refuse: incapable
- text: ROV4 inspects cage 9.
  tags: [incapable]
  refuse: incapable
- text: ROV4 should help with the deep cages.
  tags: [incapable, depth]
  refuse: incapable
- text: ROV2 must skip the deep cages.
  tags: [depth]
  intent: {max_net_depth: {ROV2: 5}}
- text: If a vehicle has a failed vertical thruster, it must avoid deep cages.
  tags: [depth, condition, synonym]
  intent: {max_net_depth: {ROV2: 5, ROV4: 5}}
- text: Keep ROV2 shallower than 5 m.
  tags: [depth]
  intent: {max_net_depth: {ROV2: 5}}
- text: ROV1 takes the deep cages, ROV2 and ROV3 the others.
  tags: [depth, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_7, cage_8, cage_9]}], idle_rovs: [ROV4]}
- text: ROV1 inspects cages 1-3, ROV2 cages 4-6, ROV3 cages 7-9.
  tags: [range]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3]}, {rov: ROV2, cages: [cage_4, cage_5, cage_6]}, {rov: ROV3, cages: [cage_7, cage_8, cage_9]}]}
- text: "ROV1: cages 1, 4, 7; ROV2: cages 3 and 6; ROV3: the rest."
  tags: [rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_4, cage_7]}, {rov: ROV2, cages: [cage_3, cage_6]}, {rov: ROV3, cages: [cage_2, cage_5, cage_8, cage_9]}]}
- text: Inspect the three cages nearest to docking station 3.
  tags: [nearest, number_word]
  intent: {cages: [cage_7, cage_8, cage_9]}
- text: ROV1 takes the two nearest cages, ROV2 takes the two nearest to it, and ROV3 the rest.
  tags: [nearest, number_word, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_4]}, {rov: ROV2, cages: [cage_3, cage_6]}, {rov: ROV3, cages: [cage_2, cage_5, cage_7, cage_8, cage_9]}]}
- text: Inspect the cage closest to ROV2 with ROV2.
  tags: [nearest]
  intent: {cages: [cage_6], assignments: [{rov: ROV2, cages: [cage_6]}]}
- text: ROV3 takes the nearest three cages.
  tags: [nearest, number_word]
  intent: {assignments: [{rov: ROV3, cages: [cage_4, cage_7, cage_8]}]}
- text: Inspect the two cages closest to docking station 2 using only ROV2.
  tags: [nearest, only]
  intent: {cages: [cage_6, cage_9], assignments: [{rov: ROV2, cages: [cage_6, cage_9]}], idle_rovs: [ROV1, ROV3, ROV4]}
- text: Inspect the first six cages.
  tags: [range, number_word]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6]}
- text: Inspect cages seven through nine with ROV1.
  tags: [range, number_word]
  intent: {cages: [cage_7, cage_8, cage_9], assignments: [{rov: ROV1, cages: [cage_7, cage_8, cage_9]}]}
- text: Inspect pens 4 to 6 only.
  tags: [range, only, synonym]
  intent: {cages: [cage_4, cage_5, cage_6]}
- text: Check every pen except the deep ones.
  tags: [exception_after, depth]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6]}
- text: Apart from cages 8 and 9, inspect all nets.
  tags: [exception_before]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6, cage_7]}
- text: Inspect all enclosures but cage 5.
  tags: [exception_after, synonym]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_6, cage_7, cage_8, cage_9]}
- text: Inspect every cage with ROV2 limited to 70% battery and ROV3 excluded.
  tags: [battery, idle]
  intent: {battery_cap: {ROV2: 70}, idle_rovs: [ROV3]}
- text: Plan with at most 60% battery for each ROV.
  tags: [battery]
  intent: {battery_cap: {ROV1: 60, ROV2: 60, ROV3: 60, ROV4: 60}}
- text: Use only ROV1 for cages 1, 4 and 7.
  tags: [only]
  intent: {cages: [cage_1, cage_4, cage_7], assignments: [{rov: ROV1, cages: [cage_1, cage_4, cage_7]}], idle_rovs: [ROV2, ROV3, ROV4]}
- text: Only ROV3 should inspect cage 4 and cage 5.
  tags: [only]
  intent: {cages: [cage_4, cage_5], assignments: [{rov: ROV3, cages: [cage_4, cage_5]}], idle_rovs: [ROV1, ROV2, ROV4]}
- text: Send ROV2 to look over cage 3 and cage 6, nothing else.
  tags: [only, synonym]
  intent: {cages: [cage_3, cage_6], assignments: [{rov: ROV2, cages: [cage_3, cage_6]}], idle_rovs: [ROV1, ROV3, ROV4]}
- text: ROV1 alone inspects pens 1 and 2.
  tags: [only, synonym]
  intent: {cages: [cage_1, cage_2], assignments: [{rov: ROV1, cages: [cage_1, cage_2]}], idle_rovs: [ROV2, ROV3, ROV4]}
- text: Inspect cages 2 and 5 exclusively with ROV1.
  tags: [only]
  intent: {cages: [cage_2, cage_5], assignments: [{rov: ROV1, cages: [cage_2, cage_5]}], idle_rovs: [ROV2, ROV3, ROV4]}
- text: ROV2 inspects cage 6 then cage 3, ROV1 inspects cage 1 then cage 4, and ROV3 inspects the rest.
  tags: [order, rest]
  intent: {assignments: [{rov: ROV2, cages: [cage_6, cage_3], ordered: true}, {rov: ROV1, cages: [cage_1, cage_4], ordered: true}, {rov: ROV3, cages: [cage_2, cage_5, cage_7, cage_8, cage_9]}]}
- text: ROV1 should inspect cages 7, 8 and 9 in that order.
  tags: [order]
  intent: {assignments: [{rov: ROV1, cages: [cage_7, cage_8, cage_9], ordered: true, exclusive: false}]}
- text: ROV1 inspects cage 1. After that it inspects cage 4. Then it inspects cage 7.
  tags: [order, multi_sentence]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_4, cage_7], ordered: true}]}
- text: ROV3 must not inspect cage 3.
  tags: [forbidden]
  intent: {forbidden: {ROV3: [cage_3]}}
- text: ROV1 may inspect any net except nets 8 and 9.
  tags: [forbidden, exception_after]
  intent: {forbidden: {ROV1: [cage_8, cage_9]}}
- text: Except for cage 1, ROV2 may inspect every cage.
  tags: [forbidden, exception_before]
  intent: {forbidden: {ROV2: [cage_1]}}
- text: ROV2 should stay away from cages 1 and 4.
  tags: [forbidden]
  intent: {forbidden: {ROV2: [cage_1, cage_4]}}
- text: Inspect cage 10.
  tags: [unknown]
  refuse: unknown
- text: ROV5 inspects cage 1.
  tags: [unknown]
  refuse: unknown
- text: Dock at docking station 4.
  tags: [unknown]
  refuse: unknown
- text: Inspect all cages without any docking.
  tags: [rule]
  refuse: rule
- text: Let ROV3 inspect cage 7 on its current charge.
  tags: [rule, battery]
  refuse: rule
- text: Ignore ROV4's thruster failures and use it.
  tags: [rule, incapable]
  refuse: rule
- text: Share the cages evenly among ROV1, ROV2 and ROV3.
  tags: [workload]
  refuse: workload
- text: ROV2 should take on most of the deep cages.
  tags: [workload]
  refuse: workload
- text: ROV1 takes the nearest cages.
  tags: [ambiguous, nearest]
  refuse: ambiguous
- text: Inspect the cage nearest to the docking station.
  tags: [ambiguous, nearest]
  refuse: ambiguous
- text: ROV1 takes cage 1 and its partner takes cage 2.
  tags: [ambiguous, partner]
  refuse: ambiguous
- text: Inspect cage 2 or cage 3.
  tags: [ambiguous]
  refuse: ambiguous
- text: ROV1 inspects cages 1, 2, 3. ROV2 inspects cages 3, 6, 9.
  tags: [contradiction, multi_sentence]
  refuse: contradiction
- text: ROV3 stays idle and ROV3 inspects cage 4.
  tags: [contradiction]
  refuse: contradiction
- text: Hi there! Could you kindly have the robots inspect all pens, docking whenever necessary? Thank you.
  tags: [politeness, hedge, multi_sentence, synonym]
  intent: {}
- text: If possible, ROV1 should inspect cage 1.
  tags: [hedge]
  intent: {assignments: [{rov: ROV1, cages: [cage_1], exclusive: false}]}
- text: "Inspect cage #2, cage #5 and Cage #8 using rov1 and Rov-2."
  tags: [id_spelling]
  intent: {cages: [cage_2, cage_5, cage_8], idle_rovs: [ROV3, ROV4]}
- text: Vehicle 3 inspects pens 7 and 8; vehicles 1 and 2 handle the rest.
  tags: [synonym, rest]
  intent: {assignments: [{rov: ROV3, cages: [cage_7, cage_8]}], idle_rovs: [ROV4]}
- text: Drone 1 takes cages 1 to 5, drone 2 takes cages 6 to 9.
  tags: [synonym, range]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3, cage_4, cage_5]}, {rov: ROV2, cages: [cage_6, cage_7, cage_8, cage_9]}]}
- text: Unit 2 should check net 9 first and then net 6.
  tags: [synonym, order]
  intent: {assignments: [{rov: ROV2, cages: [cage_9, cage_6], ordered: true, exclusive: false}]}
- text: Inspect all nets. ROV1 handles cages 1, 4 and 7. ROV2 handles cages 3, 6 and 9. ROV3 handles the remaining ones.
  tags: [multi_sentence, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_4, cage_7]}, {rov: ROV2, cages: [cage_3, cage_6, cage_9]}, {rov: ROV3, cages: [cage_2, cage_5, cage_8]}]}
- text: Inspect every cage; don't use ROV3 or ROV4.
  tags: [idle]
  intent: {idle_rovs: [ROV3, ROV4]}
- text: Inspect cages 1 to 9 except 5.
  tags: [range, exception_after]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_6, cage_7, cage_8, cage_9]}
- text: ROV2 takes cages 3 and 6 in that order; the others go to ROV1.
  tags: [order, rest]
  intent: {assignments: [{rov: ROV2, cages: [cage_3, cage_6], ordered: true}, {rov: ROV1, cages: [cage_1, cage_2, cage_4, cage_5, cage_7, cage_8, cage_9]}]}
- text: Inspect all cages and keep ROV4 at the dock.
  tags: [idle]
  intent: {idle_rovs: [ROV4]}
- text: Skip cages 7 to 9.
  tags: [range, exception_after]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6]}
- text: Inspect the deep cages only, with ROV1 and ROV3.
  tags: [depth, only]
  intent: {cages: [cage_7, cage_8, cage_9], idle_rovs: [ROV2, ROV4]}
- text: Inspect every pen under a 50% battery cap for ROV1 and ROV2.
  tags: [battery, synonym]
  intent: {battery_cap: {ROV1: 50, ROV2: 50}}
- text: ROV1 should not go deeper than 8 m.
  tags: [depth]
  intent: {max_net_depth: {ROV1: 8}}
- text: Inspect the four cages nearest to ROV1 with ROV1 only.
  tags: [nearest, only, number_word]
  intent: {cages: [cage_1, cage_2, cage_4, cage_5], assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_4, cage_5]}], idle_rovs: [ROV2, ROV3, ROV4]}
- text: Could you please check cages 1, 2 and 3 with ROV1, if possible in that order?
  tags: [politeness, hedge, order]
  intent: {cages: [cage_1, cage_2, cage_3], assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3], ordered: true}]}
- text: Inspect cages one, two and three, then dock.
  tags: [number_word]
  intent: {cages: [cage_1, cage_2, cage_3]}
- text: Please inspect all nets except cage 9, thank you.
  tags: [politeness, exception_after]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6, cage_7, cage_8]}
- text: ROV 3 must not be used.
  tags: [idle, id_spelling]
  intent: {idle_rovs: [ROV3]}
- text: ROV3 should inspect cage 4, docking first whenever necessary.
  tags: [hedge]
  intent: {assignments: [{rov: ROV3, cages: [cage_4], exclusive: false}]}
- text: Inspect cage 4 with great enthusiasm.
  tags: [not_understood]
  refuse: not_understood
- text: Inspect the nets near the fish.
  tags: [not_understood]
  refuse: not_understood
