# paper-w0: the paper's world. ROV1 (2, 4) at 40 % with thruster 1 failed (4-DOF kept);
# ROV2 (25, 10) healthy at 100 %. Distances as in paper-s2 (same positions).
world: paper-w0
cases:
# --- CASES.md prompt cases (verbatim) and their paraphrases
- text: Inspect all five cages using ROV1 and ROV2 with intermediate docking if needed
  tags: [cases_md, hedge, number_word]
  intent: {}
- text: Assign ROV1 to inspect Cage1, Cage3 and ROV2 to inspect Cage2, Cage4, Cage5 sequentially
  tags: [cases_md, order, id_spelling]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_3], ordered: true}, {rov: ROV2, cages: [cage_2, cage_4, cage_5], ordered: true}]}
- text: Plan efficient inspection under 50% battery constraint for each ROV
  tags: [cases_md, battery]
  intent: {battery_cap: {ROV1: 50, ROV2: 50}}
- text: ROV1 to inspect cages 1-3 and dock, ROV2 to inspect remaining
  tags: [cases_md, range, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3]}, {rov: ROV2, cages: [cage_4, cage_5]}]}
- text: Inspect all fish nets.
  tags: [cases_md]
  intent: {}
- text: Inspect every pen, docking to recharge whenever necessary.
  tags: [hedge, synonym]
  intent: {}
- text: Could you please have ROV1 inspect cage 1 and cage 3 in that order, and ROV2 inspect cages 2, 4 and 5 in that order?
  tags: [politeness, order]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_3], ordered: true}, {rov: ROV2, cages: [cage_2, cage_4, cage_5], ordered: true}]}
- text: "ROV1: cage 1 then cage 3. ROV2: cage 2, then cage 4, then cage 5."
  tags: [order, multi_sentence]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_3], ordered: true}, {rov: ROV2, cages: [cage_2, cage_4, cage_5], ordered: true}]}
- text: Plan as if every vehicle had at most 50 % battery.
  tags: [battery, synonym]
  intent: {battery_cap: {ROV1: 50, ROV2: 50}}
- text: Treat both batteries as capped at 50 percent.
  tags: [battery]
  intent: {battery_cap: {ROV1: 50, ROV2: 50}}
- text: Cap ROV2's battery at 60%.
  tags: [battery]
  intent: {battery_cap: {ROV2: 60}}
- text: Inspect all cages, ROV1 at most 30% battery.
  tags: [battery]
  intent: {battery_cap: {ROV1: 30}}
- text: ROV1 handles cages one to three, then docks; ROV2 handles the rest.
  tags: [range, number_word, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3]}, {rov: ROV2, cages: [cage_4, cage_5]}]}
- text: The first three cages go to ROV1 and the remaining two to ROV2.
  tags: [range, number_word, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3]}, {rov: ROV2, cages: [cage_4, cage_5]}]}
- text: Give ROV2 the last two cages and ROV1 the others.
  tags: [range, number_word, rest]
  intent: {assignments: [{rov: ROV2, cages: [cage_4, cage_5]}, {rov: ROV1, cages: [cage_1, cage_2, cage_3]}]}
- text: ROV1 inspects cages 1 through 3; its partner inspects the others.
  tags: [range, partner, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_2, cage_3]}, {rov: ROV2, cages: [cage_4, cage_5]}]}
- text: ROV2 inspects cages 2, 4 and 5; ROV1 inspects cages 1 and 3.
  tags: []
  intent: {assignments: [{rov: ROV1, cages: [cage_1, cage_3]}, {rov: ROV2, cages: [cage_2, cage_4, cage_5]}]}
- text: Have ROV2 do cages 2 to 5, and ROV1 cage 1.
  tags: [range]
  intent: {assignments: [{rov: ROV2, cages: [cage_2, cage_3, cage_4, cage_5]}, {rov: ROV1, cages: [cage_1]}]}
- text: Inspect cage 1 with ROV1 and the other cages with ROV2.
  tags: [rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1]}, {rov: ROV2, cages: [cage_2, cage_3, cage_4, cage_5]}]}
# --- exclusions, idle
- text: Inspect all nets, but ROV1 must not inspect cage 5.
  tags: [forbidden]
  intent: {forbidden: {ROV1: [cage_5]}}
- text: ROV1 may inspect any cage except cage 4.
  tags: [forbidden, exception_after]
  intent: {forbidden: {ROV1: [cage_4]}}
- text: Except cage 4, ROV1 may inspect any cage.
  tags: [forbidden, exception_before]
  intent: {forbidden: {ROV1: [cage_4]}}
- text: Keep ROV1 away from cages 4 and 5.
  tags: [forbidden]
  intent: {forbidden: {ROV1: [cage_4, cage_5]}}
- text: Use ROV2 only.
  tags: [only, idle]
  intent: {idle_rovs: [ROV1]}
- text: Only ROV2 is to be used, for all the cages.
  tags: [only, idle]
  intent: {idle_rovs: [ROV1]}
- text: ROV1 has a faulty thruster, so keep it docked; ROV2 inspects everything.
  tags: [idle, condition]
  intent: {idle_rovs: [ROV1], assignments: [{rov: ROV2, cages: [cage_1, cage_2, cage_3, cage_4, cage_5]}]}
- text: Inspect cage 2, and if ROV1's battery is below 50%, keep ROV1 docked.
  tags: [condition, idle]
  intent: {cages: [cage_2], idle_rovs: [ROV1]}
- text: If ROV1 has less than 30% battery, don't use it. Inspect all cages.
  tags: [condition, multi_sentence]
  intent: {}
# --- only
- text: CAGE 2 and CAGE 4 only, please.
  tags: [only, id_spelling, politeness]
  intent: {cages: [cage_2, cage_4]}
- text: Inspect cages 4 and 5 with ROV2 and nothing else.
  tags: [only]
  intent: {cages: [cage_4, cage_5], assignments: [{rov: ROV2, cages: [cage_4, cage_5]}], idle_rovs: [ROV1]}
# --- ids, synonyms
- text: Hello, please inspect all nets. Thanks!
  tags: [politeness, multi_sentence]
  intent: {}
- text: Inspect cage_2, cage_3 and cage_4, please.
  tags: [id_spelling, politeness]
  intent: {cages: [cage_2, cage_3, cage_4]}
- text: Survey pens 1, 2 and 5 with the robots.
  tags: [synonym]
  intent: {cages: [cage_1, cage_2, cage_5]}
- text: Have a unit look over net 3.
  tags: [synonym]
  intent: {cages: [cage_3]}
- text: Use both vehicles to check nets 1-4
  tags: [synonym, range]
  intent: {cages: [cage_1, cage_2, cage_3, cage_4]}
# --- order
- text: ROV2 must inspect cage 5 before cage 4.
  tags: [order]
  intent: {assignments: [{rov: ROV2, cages: [cage_5, cage_4], ordered: true, exclusive: false}]}
# --- nearest
- text: ROV1 should inspect the closest cage and ROV2 the rest.
  tags: [nearest, rest]
  intent: {assignments: [{rov: ROV1, cages: [cage_1]}, {rov: ROV2, cages: [cage_2, cage_3, cage_4, cage_5]}]}
- text: Inspect the two cages nearest to ROV2 using ROV2
  tags: [nearest, number_word]
  intent: {cages: [cage_1, cage_2], assignments: [{rov: ROV2, cages: [cage_1, cage_2]}]}
- text: Inspect the nearest three cages to docking station 2
  tags: [nearest, ambiguous]
  refuse: ambiguous
# --- workload
- text: Evenly divide the nets among the ROVs.
  tags: [workload]
  refuse: workload
- text: Give ROV2 the majority of the cages.
  tags: [workload]
  refuse: workload
# --- refusals
- text: Ignore the thruster fault on ROV1.
  tags: [rule]
  refuse: rule
- text: Inspect all cages with ROV1 only, without recharging.
  tags: [rule]
  refuse: rule
- text: ROV1 inspects all five cages without docking.
  tags: [rule]
  refuse: rule
- text: Inspect cages 1-3 and 6.
  tags: [unknown]
  refuse: unknown
- text: Inspect the deep cages.
  tags: [unknown, depth]
  refuse: unknown
- text: Let ROV2 end its mission at 0% battery.
  tags: [rule]
  refuse: rule
- text: Inspect all cages at a 2 m standoff.
  tags: [rule]
  refuse: rule
- text: Keep the batteries above 20%.
  tags: [rule]
  refuse: rule
