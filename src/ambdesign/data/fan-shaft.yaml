# ambdesign spec: configs/fan-unstable.yaml (the fan with its FIRST bearing II rings, statically
# unstable as a free body: the shaft and hub below were sized for those rings' masses and places)
# with a shaft and hub (rotor.shaft, rotor.disks) for the bending modes and the rigid-body-validity
# gate; everything else is fan-unstable.yaml's (tests/test_bending_gate.py checks that the two
# designs differ only there). The fan of
#   T.-J. Yeh, "Design, Analysis and Control of a Semi-active Magnetic Bearing
#   System for Rotating Machine Applications", ICINCO 2015, pp. 503-510.
# Every value says where it comes from. "assumed" marks values the paper does
# not print; they are chosen as stated and can be changed by the designer.
# For completion and validation in editors: `ambdesign schema -o ambdesign.schema.json`
# and a first line `# yaml-language-server: $schema=./ambdesign.schema.json` (see README).
name: Yeh (2015) 127 mm fan with a shaft and hub (bending check)

rotor:
  mass: 0.2 kg                     # sec. 2, "m = 0.2 kg"
  inertia_transverse: 3e-4 kg*m^2  # sec. 2 / Fig. 4 caption, about the fixed point O
  inertia_polar: 1.4e-4 kg*m^2     # sec. 2 / Fig. 4 caption as printed; the paper's own
                                   # 55 N m/rad and 2,200 rpm follow from 1.4e-5 (docs/validation.md)
  cg_to_pivot: 22 mm               # sec. 2, "L = 0.022 m", CG above O (the - m g L term of eq. 3-4)
  unbalance:
    eccentricity: 85 um            # sec. 2, "mass unbalance specification of 85 um"
  rated_speed: 4000 rpm            # abstract and sec. 2
  bearing_gap: 0.5 mm              # sec. 2, "0.25 mm (which equals half of the bearing gap)"
  vibration_limit: 0.25 mm         # sec. 2, half of the bearing gap
  clearances:                      # where the rotor can touch (docs/rotor.md, "Clearance planes")
    # Bearing II's radial air gap between its concentric stacks (Fig. 6): the paper's 0.5 mm
    # bearing gap (sec. 2), at both ends of the stacks' axial overlap, the housing stack's foot and
    # top (22.065 mm and 3 x 2 mm above; the orbit |x_O + z theta| is largest at one end). Steady
    # limit: half of it, 0.25 mm (sec. 2). Bearing I's rings face each other axially (Fig. 5):
    # moving radially they touch nothing, so they add no clearance. Bearing II's ring geometry below
    # (chosen for Table 1) has a 1.031 mm gap, not the paper's 0.5 mm: with a 0.5 mm gap (housing
    # radii 15.5-17.5 mm) the same rings give 85,900 N/m and 4.38 N*m/rad, not Table 1's 38,000 and
    # 1.4, so the geometry does not reproduce Table 1 at the paper's gap (docs/passive.md). These
    # planes state the paper's gap; the rings would default to their own 1.031 mm.
    - {name: II bottom, z: 22.065 mm, radial: 0.5 mm}   # sec. 2 gap; z: housing stack foot
    - {name: II top, z: 28.065 mm, radial: 0.5 mm}      # sec. 2 gap; z: housing stack top
  # Shaft and hub: the paper gives no drawing. CHOSEN here, plausible for the 127 mm fan, and sized
  # so that their mass properties agree with the stated ones above within 1 % (shaft-mass-properties):
  # a solid 8 mm steel shaft from 5 mm below O to 55 mm above (23.7 g) carrying, as rigid disks, the
  # thrust-disk magnet at O (NdFeB, 4-18 mm radius, 2 mm: 14.5 g), bearing I's rotor ring (43.4 mm,
  # 16.2 g), bearing II's rotor stack (25.9 mm, 10.6 g) and the impeller with its motor's outer-rotor
  # cup (the rest: 135 g at 21 mm, polar radius of gyration 31.5 mm, diametral inertia about its own
  # CG 1.78e-4 kg*m^2, that of a cup about 100 mm long).
  shaft_bottom: -5 mm
  shaft:
    - {length: 60 mm, outer_diameter: 8 mm, material: steel}
  disks:
    - {z: 0 mm, mass: 14.51 g, inertia_polar: 2.467e-6 kg*m^2, inertia_transverse: 1.239e-6 kg*m^2}
    - {z: 43.377 mm, mass: 16.21 g, inertia_polar: 1.599e-6 kg*m^2, inertia_transverse: 8.335e-7 kg*m^2}
    - {z: 25.865 mm, mass: 10.56 g, inertia_polar: 2.079e-6 kg*m^2, inertia_transverse: 1.096e-6 kg*m^2}
    - {z: 20.97 mm, mass: 135.0 g, inertia_polar: 1.3366e-4 kg*m^2, inertia_transverse: 1.7789e-4 kg*m^2}
  damping_ratio: 0.02              # assumed: the paper gives no damping (air-borne rotor, eddy
                                   # currents in the magnets); needed for finite resonance amplitudes
  # model: the free rigid rotor (translation and tilt coupled) is the default whenever every
  # bearing plane is known; here the rings give them (their force centres). With these rings the
  # fan is statically unstable as a free body (static-stability, docs/rotor.md). `model: fixed-point`
  # reads it with the paper's simplification (pivot O held radially), named as an assumption.

runup:
  acceleration: 700 rad/s^2        # assumed, 0.6 s to rated. The paper says only "as long as the
                                   # rotor accelerates fast enough" (sec. 3) and reports a successful
                                   # run-up; with the printed I_a and 2 % damping, read with the
                                   # fixed-point model, no contact at bearing II's 0.5 mm air gap needs
                                   # at least 1,411 rad/s^2 (`ambdesign runup`), about 0.2 N m of net
                                   # motor torque, a lot for a 127 mm fan. With I_a = 1.4e-5 (which the
                                   # paper's 55 N m/rad and 2,200 rpm imply) 262 rad/s^2 suffice.

passive_bearings:
  # Ring geometry: the paper gives no dimensions. These are CHOSEN (benchmarks/design_fan_passive.py,
  # docs/passive.md) so that the coaxial rigid-magnet model (NdFeB Br 1.23 T, no iron) comes as close
  # to Table 1 as it can. `use: stated` keeps the paper's Table 1 stiffnesses in the analyses and
  # shows the geometry beside it; the rings still place each bearing (its force centre) for the
  # free rigid rotor. Delete the `use` lines to design from the rings.
  - name: I                        # sec. 3, Fig. 5: two axially polarised rings in attraction
    stated:                        # Table 1 (finite elements)
      radial_stiffness: 8000 N/m
      tilt_stiffness: 16.62 N*m/rad
      axial_instability: 26300 N/m
      axial_force: 49.44 N         # upward
    use: stated                    # Table 1 drives the analyses; the rings are shown beside it
    remanence: 1.23 T              # NdFeB, sec. 3
    # radii solved for 49.44 N and 8,000 N/m (5 mm rings, 2 mm axial gap), gap plane
    # 46.877 mm above O for 16.62 N*m/rad; axial instability then 16,001 N/m (Earnshaw: 2 k_r), not 26,300
    rotor_rings:                   # on top of the rotor
      - {inner_radius: 5.468 mm, outer_radius: 12.941 mm, height: 5 mm, z: 43.377 mm, magnetization: up}
    stator_rings:                  # on the structural member above (attracting: same direction)
      - {inner_radius: 5.468 mm, outer_radius: 12.941 mm, height: 5 mm, z: 50.377 mm, magnetization: up}
  - name: II                       # sec. 3, Fig. 6: rotor stack of 4 rings, housing stack of 3,
    stated:                        # repelling, poles offset 0.2 mm downward; Table 1
      radial_stiffness: 38000 N/m
      tilt_stiffness: 1.4 N*m/rad
      axial_instability: 74400 N/m
      axial_force: -21.2 N         # downward
    use: stated
    remanence: 1.23 T
    # 2 mm x 2 mm rings on a 15 mm hub; radial gap 1.031 mm solved for 38,000 N/m, stack foot
    # 21.865 mm above O for 1.4 N*m/rad. The housing faces the lower three rotor rings with its poles
    # 0.2 mm higher (rotor below: downward force); the force comes out -26.6 N, not -21.2 N (the
    # extra rotor ring's end pole adds to the offset force; no rigid-magnet geometry met both, see docs)
    rotor_stack: {count: 4, inner_radius: 13 mm, outer_radius: 15 mm, height: 2 mm,
                  bottom: 21.865 mm, first: up, alternating: true}
    stator_stack: {count: 3, inner_radius: 16.031 mm, outer_radius: 18.031 mm, height: 2 mm,
                  bottom: 22.065 mm, first: up, alternating: true}

active_bearing:                    # sec. 4, eq. 6, Table 2
  pole_area_inner: 3.14e-4 m^2     # A1, Table 2
  pole_area_outer: 7.06e-4 m^2     # A2, Table 2
  turns: 300                       # N, Table 2
  remanence: 0.55 T                # Br of the thrust-disk magnet, Table 2
  magnet_thickness: 2 mm           # l, Table 2
  magnet_mu_r: 1.06                # mu_r, Table 2
  leakage_factor: 0.946            # eta, sec. 4 (fit to FEM, max error < 3 %)
  nominal_gap: 0.2 mm              # z0, sec. 4.1
  coil_resistance: 2.0 ohm         # assumed (not printed)
  coil_inductance: 2.12 mH         # assumed: reads the extra pole of eq. 10 at 942 rad/s as the
                                   # coil's R/L with R = 2 ohm (the paper: it "accounts for the
                                   # additional phase lag"); without it the 10 kHz loop rings
  current_limit: 3 A               # assumed amplifier limit (Fig. 12 peaks below 2.5 A)
  radial_stiffness: 1000 N/m       # sec. 4.1, finite elements
  tilt_stiffness: 0.01 N*m/rad     # sec. 4.1, finite elements

plant:
  source: identified               # sec. 4.1: eq. 10 is the nominal model of the design
  identified:                      # eq. 10: 10 (s/5027 + 1) / ((0.21 s^2 - 100,000)(s/942 + 1)) [m/A]
    num: [[10], [1.98926e-4, 1]]   # factors; 1/5027 = 1.98926e-4
    den: [[0.21, 0, -1.0e5], [1.061571e-3, 1]]   # 1/942 = 1.061571e-3

measured:                          # relative to this file; both synthetic, see their headers
  frf: fan-frf.csv                 # Figure 8 style plant response: eq. 10 + modes at 200 Hz and > 500 Hz
  actuator_force: actuator-force.csv   # Figure 7 style force against gap (eq. 6, eta 0.946, 1 % noise)

controller:                        # sec. 4.2
  bandwidth: 50 Hz                 # the designated bandwidth adopted (60 Hz fails, Fig. 9)
  recovery: null                   # automatic: smallest q meeting recovery_error
  recovery_error: 0.1
  sample_rate: 10 kHz              # assumed DSP rate (not printed)
  sweep: {from: 10 Hz, to: 100 Hz}

liftoff:                           # sec. 5, Fig. 11-12
  touchdown_gap: 0.5 mm            # assumed touchdown clearance
  time_constant: 40 ms             # assumed; the paper's trajectory settles within 0.3 s
  duration: 0.5 s

analysis:
  # speed_range: derived when absent, [0, 1.25 x rated_speed] (here 0-5,000 rpm)
  speed_points: 400
  # operating_range: derived when absent, [0, rated_speed] (here 0-4,000 rpm)
  harmonics: [1]
  frequency_range: [1 Hz, 10 kHz]  # identification range of sec. 4.1 is 10 Hz - 10 kHz
  frequency_points: 2000
  disturbance_speeds: [0 rpm, 2000 rpm, 4000 rpm]   # Fig. 13

gates:
  critical-speed-separation:
    severity: warning
    reason: >-
      The paper sizes the radial stiffness only to put the radial critical speed above rated
      (sec. 2, k_r > m W_r^2): 4,630 rpm is 15.7 % above 4,000 rpm, where API 684 asks 26 % for
      the amplification factor of the assumed 2 % damping; and it accepts the tilt crossings
      inside the operating range as transient resonances (sec. 3), which the run-up amplitude
      gate checks.
  radial-unbalance:
    severity: warning
    reason: >-
      Table 1 plus the active bearing total 47,000 N/m against an exact bound of 47,023 N/m,
      which the paper rounds to 47,000 ("just enough"); the 0.05 % shortfall (250.5 vs 250 um,
      undamped) is below the accuracy of finite-element stiffnesses. The damped
      unbalance-response gate checks the actual amplitude.
  tilt-crossing-free:
    severity: warning
    reason: >-
      The paper accepts the gyroscopic tilt resonance during run-up (sec. 3: "as long as the
      rotor accelerates fast enough, it will not collide with the stator"); the run-up
      amplitude gate checks that claim instead.
