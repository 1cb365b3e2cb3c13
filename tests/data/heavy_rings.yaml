# ambdesign spec: a second, different design for the figure tests (tests/test_figures.py):
# a heavier (0.5 kg), faster (9,000 rpm) rotor whose three passive bearings are
# computed from their ring geometry (no stated Table 1 values; a third stack 40 mm
# below O keeps the free rotor statically stable), an identified plant of the
# paper's eq. 10 form scaled to the heavier rotor, two structural modes (given
# with units, "2e-5 m/A") and no measured data. Not a real machine: it fails
# check on purpose (too little radial stiffness for 9,000 rpm) and exists to draw
# every figure for other ranges than the bundled fan's.
name: heavier, faster rotor on computed rings (figure-test fixture)

rotor:
  mass: 0.5 kg
  inertia_transverse: 9e-4 kg*m^2
  inertia_polar: 4e-4 kg*m^2
  cg_to_pivot: 22 mm
  unbalance:
    eccentricity: 85 um
  rated_speed: 9000 rpm
  bearing_gap: 0.5 mm
  vibration_limit: 0.25 mm
  damping_ratio: 0.02

runup:
  acceleration: 1500 rad/s^2

passive_bearings:
  - name: I
    remanence: 1.23 T
    rotor_rings:
      - {inner_radius: 5.468 mm, outer_radius: 12.941 mm, height: 5 mm, z: 43.377 mm, magnetization: up}
    stator_rings:
      - {inner_radius: 5.468 mm, outer_radius: 12.941 mm, height: 5 mm, z: 50.377 mm, magnetization: up}
  - name: II
    remanence: 1.23 T
    rotor_stack: {count: 4, inner_radius: 13 mm, outer_radius: 15 mm, height: 2 mm,
                  bottom: 21.865 mm, first: up, alternating: true}
    stator_stack: {count: 3, inner_radius: 16.031 mm, outer_radius: 18.031 mm, height: 2 mm,
                  bottom: 22.065 mm, first: up, alternating: true}
  - name: III
    remanence: 1.23 T
    rotor_stack: {count: 4, inner_radius: 13 mm, outer_radius: 15 mm, height: 2 mm,
                  bottom: -40 mm, first: up, alternating: true}
    stator_stack: {count: 4, inner_radius: 16.031 mm, outer_radius: 18.031 mm, height: 2 mm,
                  bottom: -40 mm, first: up, alternating: true}

active_bearing:
  pole_area_inner: 3.14e-4 m^2
  pole_area_outer: 7.06e-4 m^2
  turns: 300
  remanence: 0.55 T
  magnet_thickness: 2 mm
  magnet_mu_r: 1.06
  leakage_factor: 0.946
  nominal_gap: 0.2 mm
  coil_resistance: 2.0 ohm
  coil_inductance: 2.12 mH
  current_limit: 3 A
  radial_stiffness: 1000 N/m
  tilt_stiffness: 0.01 N*m/rad

plant:
  source: identified
  identified:
    num: [[16], [1.98926e-4, 1]]
    den: [[0.5, 0, -2.2e5], [1.061571e-3, 1]]
  structural_modes:
    - {frequency: 260 Hz, damping_ratio: 0.02, gain: "2e-5 m/A"}
    - {frequency: 900 Hz, damping_ratio: 0.01, gain: "5e-6 m/A"}

controller:
  bandwidth: 50 Hz
  recovery: null
  recovery_error: 0.1
  sample_rate: 10 kHz
  sweep: {from: 10 Hz, to: 120 Hz}

liftoff:
  touchdown_gap: 0.5 mm
  time_constant: 40 ms
  duration: 0.5 s

analysis:
  speed_range: [0 rpm, 11000 rpm]
  speed_points: 400
  operating_range: [0 rpm, 9000 rpm]
  harmonics: [1]
  frequency_range: [1 Hz, 10 kHz]
  frequency_points: 2000
  disturbance_speeds: [0 rpm, 4500 rpm, 9000 rpm]

