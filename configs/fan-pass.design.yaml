# From FAIL to PASS: the bundled fan as a free rigid body (the default reading) fails five error
# gates. Search the stated stiffnesses of both ring bearings and the run-up acceleration for the
# design with the least total passive radial stiffness that passes every error gate.
# `ambdesign design configs/fan-pass.design.yaml --out fan-pass.yaml` (docs/design.md).
spec: fan-unstable.yaml
variables:
  - {path: "passive_bearings[I].stated.radial_stiffness", low: 2000 N/m, high: 80000 N/m, scale: log}
  - {path: "passive_bearings[I].stated.tilt_stiffness", low: 0.5 N*m/rad, high: 100 N*m/rad, scale: log}
  - {path: "passive_bearings[II].stated.radial_stiffness", low: 2000 N/m, high: 80000 N/m, scale: log}
  - {path: "passive_bearings[II].stated.tilt_stiffness", low: 0.5 N*m/rad, high: 100 N*m/rad, scale: log}
  - {path: runup.acceleration, low: 100 rad/s^2, high: 20000 rad/s^2, scale: log}
objectives:
  - {minimize: radial_stiffness}
constraints:
  gates: error
algorithm: {name: ga, population: 32, generations: 20}
seed: 1
