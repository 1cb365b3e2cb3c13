# Showcase (issue 24): the paper's fan reconstructed so that it flies. The paper prints bearing II's
# Table 1 row (finite elements) but no ring dimensions. This problem searches bearing II's rings
# (sec. 3: a rotor stack of 4 alternating rings inside a housing stack of 3, repelling, poles
# dislocated 0.2 mm, NdFeB 1.23 T) so that
#   - the coaxial rigid-magnet model reproduces the Table 1 row within the 3 % its finite elements
#     support (four targets),
#   - with the paper's 0.5 mm radial air gap (sec. 2; a tie: the housing bore is the rotor stack's
#     outer radius + 0.5 mm) and the 0.2 mm offset (a tie of the housing's foot, rotor below: the
#     force on the rotor is downward),
#   - inside the fan (the stacks below bearing I, radii well inside the 127 mm frame's hub),
#   - and every error gate of `check` passes on the free rigid rotor: statically stable, running up
#     through its resonances within the clearances the stacks' 0.5 mm gap gives at the spec's
#     700 rad/s^2, and the controller's gates,
# the least magnet first (so the rings come out at the 1 mm radial width the tie below sets: a
# manufacturable minimum for sintered rings, assumed). Bearing I keeps its rings (they meet its
# Table 1 row but the Earnshaw-forbidden axial instability, docs/passive.md).
# `ambdesign design configs/fan-rings.design.yaml --out fan-rings.yaml` (docs/design.md); the
# bundled fan.yaml holds its result, and docs/passive.md records the outcome.
spec: fan.yaml
variables:
  - {path: "passive_bearings[II].rotor_stack.outer_radius", low: 6 mm, high: 20 mm}
  - {path: "passive_bearings[II].rotor_stack.height", low: 0.5 mm, high: 10 mm}
  - {path: "passive_bearings[II].rotor_stack.bottom", low: 0 mm, high: 30 mm}   # above O, below bearing I
  - {path: "passive_bearings[II].stator_stack.outer_radius", low: 7 mm, high: 30 mm}
  - path: "passive_bearings[II].rotor_stack.inner_radius"    # 1 mm radial width (assumed minimum)
    tie: "passive_bearings[II].rotor_stack.outer_radius - 1 mm"
  - path: "passive_bearings[II].stator_stack.inner_radius"   # the paper's 0.5 mm radial air gap
    tie: "passive_bearings[II].rotor_stack.outer_radius + 0.5 mm"
  - {path: "passive_bearings[II].stator_stack.height", tie: "passive_bearings[II].rotor_stack.height"}
  - path: "passive_bearings[II].stator_stack.bottom"         # sec. 3: poles dislocated 0.2 mm
    tie: "passive_bearings[II].rotor_stack.bottom + 0.2 mm"
objectives:
  - {minimize: magnet_volume}
constraints:
  gates: error                       # every error gate of check, on the free rigid rotor
  targets:                           # Table 1, bearing II (finite elements, 3 %)
    - {quantity: "passive_bearings[II].geometry.radial_stiffness", value: 38000 N/m, tolerance: 3 %}
    - {quantity: "passive_bearings[II].geometry.tilt_stiffness", value: 1.4 N*m/rad, tolerance: 3 %}
    - {quantity: "passive_bearings[II].geometry.axial_force", value: -21.2 N, tolerance: 3 %}
    - {quantity: "passive_bearings[II].geometry.axial_instability", value: 74400 N/m, tolerance: 3 %}
algorithm: {name: ga, population: 64, generations: 80}
seed: 1
