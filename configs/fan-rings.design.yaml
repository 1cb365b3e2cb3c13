# Showcase (issue 24): reconstruct bearing II's rings, which the paper does not print, so that the
# coaxial rigid-magnet model reproduces its Table 1 row within the 3 % the finite elements support,
# with the paper's 0.5 mm radial air gap (the stator stack's bore is the rotor stack's outer radius
# + 0.5 mm, a tie), on the 13 mm hub and inside the 127 mm frame.
# `ambdesign design configs/fan-rings.design.yaml --out fan-rings.yaml` (docs/design.md); the
# outcome is recorded in docs/passive.md.
spec: fan.yaml
variables:
  - {path: "passive_bearings[II].rotor_stack.count", choices: [1, 2, 3, 4, 5, 6, 7, 8]}
  - {path: "passive_bearings[II].stator_stack.count", choices: [1, 2, 3, 4, 5, 6, 7, 8]}
  - {path: "passive_bearings[II].rotor_stack.outer_radius", low: 13.5 mm, high: 25 mm}
  - {path: "passive_bearings[II].rotor_stack.height", low: 0.5 mm, high: 5 mm}
  - {path: "passive_bearings[II].rotor_stack.bottom", low: 10 mm, high: 35 mm}
  - {path: "passive_bearings[II].stator_stack.outer_radius", low: 14.5 mm, high: 40 mm}
  - path: "passive_bearings[II].stator_stack.inner_radius"
    tie: "passive_bearings[II].rotor_stack.outer_radius + 0.5 mm"
  - {path: "passive_bearings[II].stator_stack.height", tie: "passive_bearings[II].rotor_stack.height"}
  - path: "passive_bearings[II].stator_stack.bottom"   # sec. 3: the poles offset 0.2 mm (rotor below)
    tie: "passive_bearings[II].rotor_stack.bottom + 0.2 mm"
objectives:
  - {minimize: magnet_volume}
constraints:
  gates: []                          # the rings alone: Table 1 as targets
  targets:                           # Table 1, bearing II (finite elements, 3 %)
    - {quantity: "passive_bearings[II].geometry.radial_stiffness", value: 38000 N/m, tolerance: 3 %}
    - {quantity: "passive_bearings[II].geometry.tilt_stiffness", value: 1.4 N*m/rad, tolerance: 3 %}
    - {quantity: "passive_bearings[II].geometry.axial_force", value: -21.2 N, tolerance: 3 %}
    - {quantity: "passive_bearings[II].geometry.axial_instability", value: 74400 N/m, tolerance: 3 %}
algorithm: {name: ga, population: 64, generations: 100}
seed: 1
