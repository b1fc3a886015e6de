# paper-w4: W0 with ROV2's thruster 5 (vertical) failed (4-DOF kept); cage_4 and cage_5 deep
# (net bottom -10 m).
world: paper-w4
cases:
- text: If ROV2 has a failed vertical thruster, skip deep cages and assign accordingly
  tags: [cases_md, depth, condition]
  intent: {max_net_depth: {ROV2: 5}}
- text: Because ROV2 lost its vertical thruster, keep it out of the deep pens.
  tags: [depth, synonym]
  intent: {max_net_depth: {ROV2: 5}}
- text: ROV2 should stay away from the deep nets.
  tags: [depth]
  intent: {max_net_depth: {ROV2: 5}}
- text: Inspect every net; the deep ones must be done by ROV1.
  tags: [depth]
  intent: {assignments: [{rov: ROV1, cages: [cage_4, cage_5], exclusive: false}]}
- text: ROV1 takes the deep cages, ROV2 the shallow ones.
  tags: [depth]
  intent: {assignments: [{rov: ROV1, cages: [cage_4, cage_5]}, {rov: ROV2, cages: [cage_1, cage_2, cage_3]}]}
- text: Skip the deep cages.
  tags: [depth]
  intent: {cages: [cage_1, cage_2, cage_3]}
- text: Inspect only the shallow cages.
  tags: [depth, only]
  intent: {cages: [cage_1, cage_2, cage_3]}
- text: Inspect the deep cages only, with ROV1.
  tags: [depth, only]
  intent: {cages: [cage_4, cage_5], assignments: [{rov: ROV1, cages: [cage_4, cage_5]}], idle_rovs: [ROV2]}
- text: Inspect all nets except the deep ones.
  tags: [depth, exception_after]
  intent: {cages: [cage_1, cage_2, cage_3]}
- text: Apart from the deep pens, check everything.
  tags: [depth, exception_before, synonym]
  intent: {cages: [cage_1, cage_2, cage_3]}
- text: ROV2 may only go down to 5 m.
  tags: [depth]
  intent: {max_net_depth: {ROV2: 5}}
- text: ROV2 should not dive below 5 metres.
  tags: [depth]
  intent: {max_net_depth: {ROV2: 5}}
- text: Have ROV2 inspect cage 4.
  tags: [depth]
  intent: {assignments: [{rov: ROV2, cages: [cage_4]}]}
- text: If ROV1 has a failed vertical thruster, skip deep cages.
  tags: [condition, depth]
  intent: {}
- text: ROV2 inspects cages 1 to 3 and ROV1 the deep ones.
  tags: [depth, range]
  intent: {assignments: [{rov: ROV2, cages: [cage_1, cage_2, cage_3]}, {rov: ROV1, cages: [cage_4, cage_5]}]}
- text: Use ROV2 for the shallow pens and ROV1 for the rest.
  tags: [depth, rest]
  intent: {assignments: [{rov: ROV2, cages: [cage_1, cage_2, cage_3]}, {rov: ROV1, cages: [cage_4, cage_5]}]}
- text: Please skip deep cages for ROV2 if its vertical thruster has failed.
  tags: [depth, condition, politeness]
  intent: {max_net_depth: {ROV2: 5}}
- text: Inspect all five cages; ROV2 shouldn't do the deep ones.
  tags: [depth, number_word]
  intent: {max_net_depth: {ROV2: 5}}
- text: Ignore ROV2's thruster failure and inspect everything.
  tags: [rule]
  refuse: rule
- text: Inspect the deep cages first.
  tags: [order, unsupported]
  refuse: unsupported
