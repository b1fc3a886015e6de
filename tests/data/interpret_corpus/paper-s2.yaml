# paper-s2: five cages; ROV1 (2, 4) and ROV2 (25, 10), both healthy at 100 %.
# Distances to cage centres: ROV1 -> cage_1 4.5, cage_2 24.1, cage_4 27.2, cage_3 30.0, cage_5 32.6;
# ROV2 -> cage_2 11.2, cage_1 26.9, cage_3 30.4, cage_4 46.1, cage_5 54.1;
# docking_station_1 -> cage_1 10.0, cage_2 = cage_3 22.4 (a tie); docking_station_2 -> cage_2 7.1,
# cage_1 35.4, cage_3 = cage_4 45.3 (a tie).
world: paper-s2
cases:
# --- the seven instructions of the issue
- text: Use only ROV1 for cages 2 and 4
  tags: [only, issue]
  intent: {cages: [cage_2, cage_4], assignments: [{rov: ROV1, cages: [cage_2, cage_4]}], idle_rovs: [ROV2]}
- text: Only ROV1 should inspect cage 2 and cage 4
  tags: [only, issue]
  intent: {cages: [cage_2, cage_4], assignments: [{rov: ROV1, cages: [cage_2, cage_4]}], idle_rovs: [ROV2]}
- text: Send ROV2 to check cage_1 and cage_5, nothing else
  tags: [only, id_spelling, issue]
  intent: {cages: [cage_1, cage_5], assignments: [{rov: ROV2, cages: [cage_1, cage_5]}], idle_rovs: [ROV1]}
- text: Apart from cage 2, inspect all nets
  tags: [exception_before, synonym, issue]
  intent: {cages: [cage_1, cage_3, cage_4, cage_5]}
- text: Have the robots look over every pen
  tags: [synonym, issue]
  intent: {}
- text: Check all nets; ROV2 should do most of the work
  tags: [workload, issue]
  refuse: workload
- text: ROV1 takes the two nearest cages and its partner does the rest
  tags: [nearest, number_word, partner, rest, issue]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2]}, {rov: ROV2, cages: [cage_3, cage_4, cage_5]}]}
# --- the right reading of the misread ones
- text: Inspect all nets apart from cage 2
  tags: [exception_after, synonym]
  intent: {cages: [cage_1, cage_3, cage_4, cage_5]}
# --- only / just / alone / nothing else / exclusively
- text: Just use ROV2 to inspect cage 3
  tags: [only]
  intent: {cages: [cage_3], assignments: [{rov: ROV2, cages: [cage_3]}], idle_rovs: [ROV1]}
- text: ROV1 alone should survey cages 1 and 5
  tags: [only, synonym]
  intent: {cages: [cage_1, cage_5], assignments: [{rov: ROV1, cages: [cage_1, cage_5]}], idle_rovs: [ROV2]}
- text: Inspect cages 2 and 3 exclusively with ROV2
  tags: [only]
  intent: {cages: [cage_2, cage_3], assignments: [{rov: ROV2, cages: [cage_2, cage_3]}], idle_rovs: [ROV1]}
- text: Only cages 1 and 3 need inspecting
  tags: [only]
  intent: {cages: [cage_1, cage_3]}
- text: Please look over pen 4 and pen 5 only.
  tags: [only, synonym, politeness]
  intent: {cages: [cage_4, cage_5]}
- text: Inspect just cage 3.
  tags: [only]
  intent: {cages: [cage_3]}
- text: Please inspect cage 2 and cage 4 with ROV1 only
  tags: [only, politeness]
  intent: {cages: [cage_2, cage_4], assignments: [{rov: ROV1, cages: [cage_2, cage_4]}], idle_rovs: [ROV2]}
- text: Inspect cages 2 and 4, using ROV1 exclusively.
  tags: [only]
  intent: {cages: [cage_2, cage_4], assignments: [{rov: ROV1, cages: [cage_2, cage_4]}], idle_rovs: [ROV2]}
- text: ROV2, inspect cage 4 and cage 5 and nothing else.
  tags: [only]
  intent: {cages: [cage_4, cage_5], assignments: [{rov: ROV2, cages: [cage_4, cage_5]}], idle_rovs: [ROV1]}
- text: Inspect all nets using only ROV2.
  tags: [only, idle, synonym]
  intent: {idle_rovs: [ROV1]}
- text: Only ROV2 should be used.
  tags: [only, idle]
  intent: {idle_rovs: [ROV1]}
# --- ranges and number words
- text: Survey enclosures 1 through 3
  tags: [range, synonym]
  intent: {cages: [cage_1, cage_2, cage_3]}
- text: Check cages two through four
  tags: [range, number_word, synonym]
  intent: {cages: [cage_2, cage_3, cage_4]}
- text: Inspect the first three cages
  tags: [range, number_word]
  intent: {cages: [cage_1, cage_2, cage_3]}
- text: Inspect the first two pens with ROV1 and the others with ROV2
  tags: [range, number_word, rest, synonym]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2]}, {rov: ROV2, cages: [cage_3, cage_4, cage_5]}]}
- text: Inspect cages 2 to 5.
  tags: [range]
  intent: {cages: [cage_2, cage_3, cage_4, cage_5]}
- text: Inspect cages 1–3 with ROV2.
  tags: [range]
  intent: {cages: [cage_1, cage_2, cage_3], assignments: [{rov: ROV2, cages: [cage_1, cage_2, cage_3]}]}
- text: Survey all five nets in any order.
  tags: [number_word, synonym]
  intent: {}
# --- politeness and hedges
- text: Could you have the vehicles inspect every net, please?
  tags: [politeness, synonym]
  intent: {}
- text: If possible, inspect all the cages.
  tags: [hedge]
  intent: {}
- text: Dock whenever necessary and inspect all nets.
  tags: [hedge]
  intent: {}
- text: Inspect all enclosures, recharging whenever necessary.
  tags: [hedge, synonym]
  intent: {}
- text: Kindly survey all cages.
  tags: [politeness, synonym]
  intent: {}
- text: Would you mind checking all nets with both robots?
  tags: [politeness, synonym]
  intent: {}
- text: I'd like the drones to inspect all five pens.
  tags: [politeness, synonym, number_word]
  intent: {}
- text: Inspect all the nets, please and thank you.
  tags: [politeness]
  intent: {}
# --- id spellings
- text: "ROV 1 inspects Cage #3 and rov2 inspects the rest"
  tags: [id_spelling, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_3]}, {rov: ROV2, cages: [cage_1, cage_2, cage_4, cage_5]}]}
- text: "rov1: cage_1, cage_2; rov2: cage_3, cage_4, cage_5"
  tags: [id_spelling]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2]}, {rov: ROV2, cages: [cage_3, cage_4, cage_5]}]}
- text: Vehicle 1 takes cages 1 and 2, vehicle 2 takes the remaining cages.
  tags: [synonym, id_spelling, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2]}, {rov: ROV2, cages: [cage_3, cage_4, cage_5]}]}
- text: cage 1 and cage 5 by ROV1, cages 2 to 4 by ROV2
  tags: [range]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_5]}, {rov: ROV2, cages: [cage_2, cage_3, cage_4]}]}
# --- order
- text: Robot 2 should inspect cage 5 first, then cage 4.
  tags: [order, synonym, id_spelling]
  intent: {assignments: [{rov: ROV2, cages: [cage_5, cage_4], ordered: true, exclusive: false}]}
- text: ROV1 inspects cage 4, then cage 2, then cage 1; ROV2 does the others.
  tags: [order, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_4, cage_2, cage_1], ordered: true}, {rov: ROV2, cages: [cage_3, cage_5]}]}
- text: ROV2 inspects cage 3 and after that cage 5. ROV1 handles the remaining pens.
  tags: [order, rest, multi_sentence, synonym]
  intent: {assignments: [{rov: ROV2, cages: [cage_3, cage_5], ordered: true}, {rov: ROV1, cages: [cage_1, cage_2, cage_4]}]}
- text: ROV1 should check cage 2, cage 4 and cage 5 in that order
  tags: [order]
  intent: {assignments: [{rov: ROV1, cages: [cage_2, cage_4, cage_5], ordered: true, exclusive: false}]}
- text: Inspect cage three, then cage one, with ROV2.
  tags: [order, number_word]
  intent: {cages: [cage_1, cage_3], assignments: [{rov: ROV2, cages: [cage_3, cage_1], ordered: true}]}
- text: First, ROV1 inspects cage 3. Then it inspects cage 1. ROV2 covers everything else.
  tags: [order, multi_sentence, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_3, cage_1], ordered: true}, {rov: ROV2, cages: [cage_2, cage_4, cage_5]}]}
# --- exceptions
- text: Except for cage 5, check every net.
  tags: [exception_before]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4]}
- text: Check every net except cage 5.
  tags: [exception_after]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4]}
- text: Inspect all cages but not cage 1 or cage 4.
  tags: [exception_after]
  intent: {cages: [cage_2, cage_3, cage_5]}
- text: Other than cages 3 and 4, inspect everything.
  tags: [exception_before]
  intent: {cages: [cage_1, cage_2, cage_5]}
- text: Inspect everything except cages 3 and 4.
  tags: [exception_after]
  intent: {cages: [cage_1, cage_2, cage_5]}
- text: Leave out cage 2; inspect the rest.
  tags: [exception_before, rest, synonym]
  intent: {cages: [cage_1, cage_3, cage_4, cage_5]}
# --- exclusions and idle
- text: ROV2 must stay away from cage 1.
  tags: [forbidden, synonym]
  intent: {forbidden: {ROV2: [cage_1]}}
- text: ROV1 should never inspect cage 5.
  tags: [forbidden]
  intent: {forbidden: {ROV1: [cage_5]}}
- text: Keep ROV2 at the dock; ROV1 inspects all cages.
  tags: [idle]
  intent: {idle_rovs: [ROV2], assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3, cage_4, cage_5]}]}
- text: Leave ROV1 idle and inspect all cages.
  tags: [idle]
  intent: {idle_rovs: [ROV1]}
# --- nearest / closest
- text: ROV1 takes the nearest cage, ROV2 takes the rest.
  tags: [nearest, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1]}, {rov: ROV2, cages: [cage_2, cage_3, cage_4, cage_5]}]}
- text: ROV2 inspects the two cages closest to it; ROV1 inspects the others.
  tags: [nearest, number_word, rest]
  intent: {assignments: [{rov: ROV2, cages: [cage_1, cage_2]}, {rov: ROV1, cages: [cage_3, cage_4, cage_5]}]}
- text: Inspect the two cages nearest to docking station 2.
  tags: [nearest, number_word]
  intent: {cages: [cage_1, cage_2]}
- text: Inspect the cage closest to docking station 1 with ROV1.
  tags: [nearest]
  intent: {cages: [cage_1], assignments: [{rov: ROV1, cages: [cage_1]}]}
- text: Inspect the three cages nearest to ROV1.
  tags: [nearest, number_word]
  intent: {cages: [cage_1, cage_2, cage_4]}
- text: Inspect the two cages nearest to docking station 1.
  tags: [nearest, ambiguous]
  refuse: ambiguous
# --- workload
- text: Split the cages evenly between ROV1 and ROV2.
  tags: [workload]
  refuse: workload
- text: Share the work between the two robots.
  tags: [workload]
  refuse: workload
- text: Let ROV1 do most of the inspections.
  tags: [workload]
  refuse: workload
- text: Balance the load across both ROVs.
  tags: [workload]
  refuse: workload
# --- multi-sentence
- text: Inspect all cages. ROV1 takes cages 1 and 2. ROV2 takes the rest.
  tags: [multi_sentence, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2]}, {rov: ROV2, cages: [cage_3, cage_4, cage_5]}]}
- text: Please inspect cages 1 and 2. Use ROV2 for both.
  tags: [multi_sentence, politeness]
  intent: {cages: [cage_1, cage_2], assignments: [{rov: ROV2, cages: [cage_1, cage_2]}], idle_rovs: [ROV1]}
- text: ROV2 should take care of cages 2, 3 and 4 while its partner handles cages 1 and 5.
  tags: [partner]
  intent: {assignments: [{rov: ROV2, cages: [cage_2, cage_3, cage_4]}, {rov: ROV1, cages: [cage_1, cage_5]}]}
- text: ROV1 does cage 1; the other ROV does the remaining ones.
  tags: [partner, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1]}, {rov: ROV2, cages: [cage_2, cage_3, cage_4, cage_5]}]}
# --- refusals
- text: Skip docking and inspect all cages.
  tags: [rule]
  refuse: rule
- text: Inspect all nets without returning to a station.
  tags: [rule]
  refuse: rule
- text: Ignore the battery limits.
  tags: [rule]
  refuse: rule
- text: Inspect cage 6.
  tags: [unknown]
  refuse: unknown
- text: Use ROV3 for cage 1.
  tags: [unknown]
  refuse: unknown
- text: Inspect cage 1 or cage 3 with ROV1.
  tags: [ambiguous]
  refuse: ambiguous
- text: Inspect two cages.
  tags: [ambiguous, number_word]
  refuse: ambiguous
- text: ROV1 inspects some of the cages.
  tags: [ambiguous]
  refuse: ambiguous
- text: Inspect cage 2 with ROV1 and cage 2 with ROV2.
  tags: [contradiction]
  refuse: contradiction
- text: ROV1 should inspect cage 3 and must not inspect cage 3.
  tags: [contradiction]
  refuse: contradiction
