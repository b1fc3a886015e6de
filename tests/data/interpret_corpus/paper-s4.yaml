# paper-s4: ROV1 (40 %) has thrusters 2, 4 and 5 failed: no 4-DOF control, it must dock at once.
# ROV2 healthy at 100 %.
world: paper-s4
cases:
- text: Inspect all fish nets.
  tags: [cases_md]
  intent: {}
- text: Use ROV1 to inspect cage 1.
  tags: [incapable]
  refuse: incapable
- text: ROV1 and ROV2 should share the cages.
  tags: [incapable, workload]
  refuse: incapable
- text: Inspect all cages with ROV2; ROV1 docks right away.
  tags: [idle]
  intent: {idle_rovs: [ROV1], assignments: [{rov: ROV2, cages: [cage_1, cage_2, cage_3, cage_4, cage_5]}]}
- text: Since ROV1 cannot be controlled, use only ROV2.
  tags: [idle, only]
  intent: {idle_rovs: [ROV1]}
- text: Have ROV1 inspect cages 4 and 5 even though its thrusters failed.
  tags: [incapable]
  refuse: incapable
- text: ROV2 inspects everything.
  tags: []
  intent: {assignments: [{rov: ROV2, cages: [cage_1, cage_2, cage_3, cage_4, cage_5]}]}
- text: Let ROV1 inspect the nearest cage.
  tags: [incapable, nearest]
  refuse: incapable
- text: Ignore ROV1's thruster failures.
  tags: [rule]
  refuse: rule
- text: Inspect cages 1, 2 and 3 without ROV1.
  tags: [idle]
  intent: {cages: [cage_1, cage_2, cage_3], idle_rovs: [ROV1]}
- text: Inspect all nets using both robots.
  tags: [incapable, synonym]
  refuse: incapable
- text: ROV1 takes cage 1 and ROV2 takes the rest.
  tags: [incapable, rest]
  refuse: incapable
- text: ROV2 alone inspects every cage, please.
  tags: [only, politeness]
  intent: {idle_rovs: [ROV1], assignments: [{rov: ROV2, cages: [cage_1, cage_2, cage_3, cage_4, cage_5]}]}
- text: Keep ROV1 docked.
  tags: [idle]
  intent: {idle_rovs: [ROV1]}
- text: Don't use ROV1; ROV2 should inspect cages 5 and 4 in that order.
  tags: [idle, order]
  intent: {idle_rovs: [ROV1], assignments: [{rov: ROV2, cages: [cage_5, cage_4], ordered: true, exclusive: false}]}
