# ambdesign study: production tolerances of the bundled fan (configs/fan.yaml).
# `ambdesign study configs/fan-tolerance.yaml` gives the yield of every gate but the
# time-domain ones; docs/studies.md explains each key. The spreads are ASSUMED
# typical values, not from the paper: a few percent on magnet-derived stiffnesses
# and forces (remanence and dimensional tolerances of sintered NdFeB), grams on
# the mass, tens of micrometres on the actuator gap.
spec: fan.yaml
overrides: {rotor.model: fixed-point}   # the paper's model (pivot O held radially); the free rigid rotor
                                        # with these rings is statically unstable (docs/rotor.md)
samples: 10000
seed: 7
sampler: sobol
parameters:
  - {path: rotor.mass, distribution: normal, std: 1 %}
  - {path: rotor.unbalance.eccentricity, distribution: uniform, low: 75 um, high: 95 um}
  - {path: "passive_bearings[I].stated.radial_stiffness", distribution: normal, std: 3 %}
  - {path: "passive_bearings[I].stated.tilt_stiffness", distribution: normal, std: 3 %}
  - {path: "passive_bearings[I].stated.axial_force", distribution: normal, std: 2 %}
  - {path: "passive_bearings[II].stated.radial_stiffness", distribution: normal, std: 3 %}
  - {path: "passive_bearings[II].stated.axial_force", distribution: normal, std: 2 %}
  - {path: active_bearing.nominal_gap, distribution: normal, std: 10 um}
  - {path: active_bearing.remanence, distribution: uniform, low: 0.53 T, high: 0.57 T}
gates: all
