# farm-w7: seven cages, cage_7 deep (-12 m). ROV1 (-6, 8) healthy at 100 %; ROV2 (58, 10) healthy
# at 20 % (recharges first); ROV3 (30, 12) thrusters 2, 4, 5 failed: no 4-DOF control.
# Nearest cages: ROV1 1, 5, 2, 6, 3, 7, 4; ROV2 4, 7, 3, 6, 2, 5, 1;
# docking_station_1 (-10, 10) 1, 5, 2, 6, 3, 7, 4; docking_station_2 (62, 14) 4, 7, 3, 6, 2, 5, 1.
world: farm-w7
cases:
- text: Inspect all fish nets.
  tags: []
  intent: {}
- text: Inspect all seven cages with ROV1 and ROV2.
  tags: [number_word, idle]
  intent: {idle_rovs: [ROV3]}
- text: Use ROV1 and ROV2; ROV3 stays docked.
  tags: [idle]
  intent: {idle_rovs: [ROV3]}
- text: Inspect all cages with every ROV except ROV3.
  tags: [idle, exception_after]
  intent: {idle_rovs: [ROV3]}
- text: Use ROV3 for cage 6.
  tags: [incapable]
  refuse: incapable
- text: ROV3 inspects cage 2.
  tags: [incapable]
  refuse: incapable
- text: Inspect all pens with all three vehicles.
  tags: [incapable, synonym]
  refuse: incapable
- text: ROV1 inspects cages 1-4, ROV2 the rest.
  tags: [range, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3, cage_4]}, {rov: ROV2, cages: [cage_5, cage_6, cage_7]}]}
- text: ROV1 takes the three nearest cages and ROV2 the rest.
  tags: [nearest, number_word, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_5]}, {rov: ROV2, cages: [cage_3, cage_4, cage_6, cage_7]}]}
- text: ROV2 takes the two cages nearest to it; ROV1 takes the remaining ones.
  tags: [nearest, number_word, rest]
  intent: {assignments: [{rov: ROV2, cages: [cage_4, cage_7]}, {rov: ROV1, cages: [cage_1, cage_2, cage_3, cage_5, cage_6]}]}
- text: Inspect the two cages closest to docking station 2.
  tags: [nearest, number_word]
  intent: {cages: [cage_4, cage_7]}
- text: Inspect the three cages nearest docking station 1 with ROV1.
  tags: [nearest, number_word]
  intent: {cages: [cage_1, cage_2, cage_5], assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_5]}]}
- text: ROV1 takes the nearest four cages and its partner does the rest.
  tags: [partner, ambiguous]
  refuse: ambiguous
- text: Inspect cages 1 through 7.
  tags: [range]
  intent: {}
- text: Inspect cages five to seven.
  tags: [range, number_word]
  intent: {cages: [cage_5, cage_6, cage_7]}
- text: Inspect the first four cages.
  tags: [range, number_word]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4]}
- text: Inspect the last three pens using ROV1.
  tags: [range, number_word, synonym]
  intent: {cages: [cage_5, cage_6, cage_7], assignments: [{rov: ROV1, cages: [cage_5, cage_6, cage_7]}]}
- text: Inspect every net apart from cage 7.
  tags: [exception_after]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6]}
- text: Except for the deep cage, inspect everything.
  tags: [exception_before, depth]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6]}
- text: Skip cage 3 and cage 6; inspect the others.
  tags: [exception_before, rest]
  intent: {cages: [cage_1, cage_2, cage_4, cage_5, cage_7]}
- text: ROV2 inspects cage 4 without recharging first.
  tags: [rule, battery]
  refuse: rule
- text: ROV2 has only 20% battery; let ROV1 do all the cages.
  tags: [battery, condition]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6, cage_7]}]}
- text: Let ROV1 inspect everything.
  tags: []
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3, cage_4, cage_5, cage_6, cage_7]}]}
- text: Only ROV1 should be used.
  tags: [only, idle]
  intent: {idle_rovs: [ROV2, ROV3]}
- text: Use ROV1 alone.
  tags: [only, idle]
  intent: {idle_rovs: [ROV2, ROV3]}
- text: Use only ROV2 for cages 3 and 4.
  tags: [only]
  intent: {cages: [cage_3, cage_4], assignments: [{rov: ROV2, cages: [cage_3, cage_4]}], idle_rovs: [ROV1, ROV3]}
- text: Send ROV1 to inspect cage 5 and cage 6, nothing else.
  tags: [only]
  intent: {cages: [cage_5, cage_6], assignments: [{rov: ROV1, cages: [cage_5, cage_6]}], idle_rovs: [ROV2, ROV3]}
- text: ROV1 inspects cage 2, then cage 1, then cage 5; ROV2 covers the other cages.
  tags: [order, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_2, cage_1, cage_5], ordered: true}, {rov: ROV2, cages: [cage_3, cage_4, cage_6, cage_7]}]}
- text: Have ROV2 check cage 4 first, and after that cage 7.
  tags: [order]
  intent: {assignments: [{rov: ROV2, cages: [cage_4, cage_7], ordered: true}]}
- text: ROV1 should inspect cages 1, 2 and 3 in that order.
  tags: [order]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3], ordered: true, exclusive: false}]}
- text: Inspect all cages under a 50% battery cap for each vehicle.
  tags: [battery, synonym]
  intent: {battery_cap: {ROV1: 50, ROV2: 50, ROV3: 50}}
- text: Plan as if ROV1 had only 60% battery.
  tags: [battery]
  intent: {battery_cap: {ROV1: 60}}
- text: ROV1 must not inspect the deep cage.
  tags: [depth, forbidden]
  intent: {forbidden: {ROV1: [cage_7]}}
- text: ROV2 should never inspect cage 7 or cage 4.
  tags: [forbidden]
  intent: {forbidden: {ROV2: [cage_4, cage_7]}}
- text: ROV1 may inspect anything but cage 4.
  tags: [forbidden, exception_after]
  intent: {forbidden: {ROV1: [cage_4]}}
- text: Apart from cage 1, ROV2 may inspect any cage.
  tags: [forbidden, exception_before]
  intent: {forbidden: {ROV2: [cage_1]}}
- text: Inspect cage 8.
  tags: [unknown]
  refuse: unknown
- text: Use ROV4 for cage 1.
  tags: [unknown]
  refuse: unknown
- text: Dock at docking station 3.
  tags: [unknown]
  refuse: unknown
- text: Split the pens evenly between ROV1 and ROV2.
  tags: [workload]
  refuse: workload
- text: ROV1 should do most of the work.
  tags: [workload]
  refuse: workload
- text: Divide the work fairly between the working robots.
  tags: [workload]
  refuse: workload
- text: Please, if possible, inspect cages 1 to 3 with ROV1 and cages 4 to 7 with ROV2.
  tags: [politeness, hedge, range]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3]}, {rov: ROV2, cages: [cage_4, cage_5, cage_6, cage_7]}]}
- text: "Could you have rov1 survey Cage #5 and Cage #6?"
  tags: [politeness, id_spelling, synonym]
  intent: {assignments: [{rov: ROV1, cages: [cage_5, cage_6]}]}
- text: ROV 1 inspects cage_1; Rov 2 inspects cage_4. Nothing else.
  tags: [id_spelling, only, multi_sentence]
  intent: {cages: [cage_1, cage_4], assignments: [{rov: ROV1, cages: [cage_1]}, {rov: ROV2, cages: [cage_4]}]}
- text: "Inspect cage 1 and cage 4 only: cage 1 with ROV1, cage 4 with ROV2."
  tags: [only]
  intent: {cages: [cage_1, cage_4], assignments: [{rov: ROV1, cages: [cage_1]}, {rov: ROV2, cages: [cage_4]}]}
- text: ROV1 takes cage 1 or cage 2.
  tags: [ambiguous]
  refuse: ambiguous
- text: Inspect a few cages.
  tags: [ambiguous]
  refuse: ambiguous
- text: Inspect the nearest cage.
  tags: [ambiguous, nearest]
  refuse: ambiguous
- text: ROV1 inspects cages 1, 2, 5 and 6. ROV2 takes care of the others.
  tags: [multi_sentence, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_5, cage_6]}, {rov: ROV2, cages: [cage_3, cage_4, cage_7]}]}
- text: First ROV1 inspects cage 6, then cage 5. ROV2 does the remaining cages.
  tags: [order, multi_sentence, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_6, cage_5], ordered: true}, {rov: ROV2, cages: [cage_1, cage_2, cage_3, cage_4, cage_7]}]}
- text: Inspect all nets; ROV2 should inspect cage 4 and cage 3, in that order.
  tags: [order]
  intent: {assignments: [{rov: ROV2, cages: [cage_4, cage_3], ordered: true, exclusive: false}]}
- text: Keep ROV2 out of the deep cage and ROV3 docked.
  tags: [depth, idle]
  intent: {forbidden: {ROV2: [cage_7]}, idle_rovs: [ROV3]}
- text: Inspect cages 2 through 5, except cage 3.
  tags: [range, exception_after]
  intent: {cages: [cage_2, cage_4, cage_5]}
- text: Inspect all cages except cages 1, 2 and 3.
  tags: [exception_after]
  intent: {cages: [cage_4, cage_5, cage_6, cage_7]}
- text: Other than the first two cages, inspect everything with ROV1.
  tags: [exception_before, range, number_word]
  intent: {cages: [cage_3, cage_4, cage_5, cage_6, cage_7], assignments: [{rov: ROV1, cages: [cage_3, cage_4, cage_5, cage_6, cage_7]}]}
- text: Inspect every cage without using ROV3.
  tags: [idle]
  intent: {idle_rovs: [ROV3]}
- text: Inspect all nets without docking.
  tags: [rule]
  refuse: rule
- text: Return ROV2 to docking station 1 at the end.
  tags: [unsupported]
  refuse: unsupported
- text: ROV1 inspects the cages closest to it.
  tags: [ambiguous, nearest]
  refuse: ambiguous
- text: ROV2 takes the nearest two cages to docking station 2, ROV1 takes the others.
  tags: [nearest, number_word, rest]
  intent: {assignments: [{rov: ROV2, cages: [cage_4, cage_7]}, {rov: ROV1, cages: [cage_1, cage_2, cage_3, cage_5, cage_6]}]}
- text: Let the robots inspect pens 1, 3, 5 and 7.
  tags: [synonym]
  intent: {cages: [cage_1, cage_3, cage_5, cage_7]}
- text: ROV1 and ROV2 inspect all cages; ROV2 must not inspect cage 1.
  tags: [forbidden, idle]
  intent: {idle_rovs: [ROV3], forbidden: {ROV2: [cage_1]}}
- text: Inspect all cages with ROV2 capped at 50% battery.
  tags: [battery]
  intent: {battery_cap: {ROV2: 50}}
- text: Inspect cage 2 and cage 5 with ROV1, then dock.
  tags: []
  intent: {cages: [cage_2, cage_5], assignments: [{rov: ROV1, cages: [cage_2, cage_5]}]}
- text: Inspect all pens. ROV1 must inspect cage 7.
  tags: [multi_sentence]
  intent: {assignments: [{rov: ROV1, cages: [cage_7], exclusive: false}]}
- text: Inspect cages 1-7 but not 4.
  tags: [range, exception_after]
  intent: {cages: [cage_1, cage_2, cage_3, cage_5, cage_6, cage_7]}
- text: Ignore the low battery of ROV2 and inspect all nets.
  tags: [rule, battery]
  refuse: rule
- text: Inspect cage 3 by ROV2 and cage 3 by ROV1.
  tags: [contradiction]
  refuse: contradiction
- text: Please inspect cages 4 and 7 with ROV2 exclusively, thanks.
  tags: [only, politeness]
  intent: {cages: [cage_4, cage_7], assignments: [{rov: ROV2, cages: [cage_4, cage_7]}], idle_rovs: [ROV1, ROV3]}
- text: Inspect every enclosure, docking whenever necessary, with ROV1 and ROV2.
  tags: [hedge, synonym, idle]
  intent: {idle_rovs: [ROV3]}
- text: Could you inspect cages 6 and 7 with robot 2, please?
  tags: [politeness, synonym, id_spelling]
  intent: {cages: [cage_6, cage_7], assignments: [{rov: ROV2, cages: [cage_6, cage_7]}]}
- text: ROV2 inspects the cage nearest docking station 2 and then cage 3.
  tags: [nearest, order]
  intent: {assignments: [{rov: ROV2, cages: [cage_4, cage_3], ordered: true}]}
- text: Check cages three and four only.
  tags: [only, number_word]
  intent: {cages: [cage_3, cage_4]}
- text: Don't inspect cage 2.
  tags: [exception_after]
  intent: {cages: [cage_1, cage_3, cage_4, cage_5, cage_6, cage_7]}
