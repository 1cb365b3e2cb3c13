# ambdesign study: design-space exploration of the bundled fan (configs/fan.yaml):
# how fast may it run, and how heavy may the rotor be, with every error gate passing?
spec: fan.yaml
overrides: {rotor.model: fixed-point}   # the paper's model (pivot O held radially); the free rigid rotor
                                        # with these rings is statically unstable (docs/rotor.md)
grid:
  - {path: rotor.rated_speed, range: [3000 rpm, 5000 rpm], points: 21}
  - {path: rotor.mass, range: [150 g, 250 g], points: 11}
gates: [radial-resonance-free, tilt-stability, unbalance-amplitude, actuator-direction, current-headroom]
objectives:
  - {of: rotor.rated_speed, goal: max}
  - {of: rotor.mass, goal: max}
