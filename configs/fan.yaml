# ambdesign spec: the magnetically levitated 127 mm axial fan of
#   T.-J. Yeh, "Design, Analysis and Control of a Semi-active Magnetic Bearing
#   System for Rotating Machine Applications", ICINCO 2015, pp. 503-510.
# Every value says where it comes from. "assumed" marks values the paper does
# not print; they are chosen as stated and can be changed by the designer.
# For completion and validation in editors: `ambdesign schema -o ambdesign.schema.json`
# and a first line `# yaml-language-server: $schema=./ambdesign.schema.json` (see README).
name: Yeh (2015) 127 mm semi-active magnetically levitated axial fan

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
  # clearances: where the rotor can touch (docs/rotor.md, "Clearance planes"). Not stated: they
  # default to bearing II's radial air gap between its concentric stacks (Fig. 6), 0.5 mm, the
  # paper's bearing gap (sec. 2: 0.25 mm "equals half of the bearing gap"), at both ends of the
  # stacks' axial overlap; steady limit half of it. Bearing I's rings face each other axially
  # (Fig. 5): moving radially they touch nothing, so they add no clearance.
  damping_ratio: 0.02              # assumed: the paper gives no damping (air-borne rotor, eddy
                                   # currents in the magnets); needed for finite resonance amplitudes
  # model: the free rigid rotor (translation and tilt coupled) is the default whenever every
  # bearing plane is known; here the rings give them (their force centres). With bearing II's rings
  # below (force centre 9.45 mm above O) the fan is statically stable as a free body
  # (static-stability, docs/rotor.md); with the first rings, 18.6 mm above O, it was not
  # (fan-unstable.yaml). `model: fixed-point` reads it with the paper's simplification (pivot O
  # held radially), named as an assumption.

runup:
  acceleration: 700 rad/s^2        # assumed, 0.6 s to rated. The paper says only "as long as the
                                   # rotor accelerates fast enough" (sec. 3) and reports a successful
                                   # run-up; `ambdesign runup` gives the least acceleration that keeps
                                   # the orbit inside bearing II's 0.5 mm air gap for this spec.

passive_bearings:
  # Ring geometry: the paper gives no dimensions. Bearing I's rings are CHOSEN
  # (benchmarks/design_fan_passive.py) to meet three of its Table 1 values; bearing II's are FOUND by
  # `ambdesign design fan-rings.design.yaml` (docs/passive.md): its four Table 1 values within 3 %,
  # the paper's 0.5 mm radial gap and 0.2 mm pole offset, every error gate passing. The coaxial
  # rigid-magnet model (NdFeB Br 1.23 T, no iron) computes them. `use: stated` keeps the paper's
  # Table 1 stiffnesses in the analyses and shows the geometry beside it; the rings still place each
  # bearing (its force centre) for the free rigid rotor. Delete the `use` lines to design from the rings.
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
    # Found by `ambdesign design fan-rings.design.yaml` (ga, seed 1, generation 80 of 80; 5,120
    # candidates), rounded to 1 um: 1 mm x 3.7 mm rings, the rotor stack 5.762-6.762 mm from its
    # foot 5.334 mm above O, the housing stack across the paper's 0.5 mm radial gap with its poles
    # 0.2 mm higher (rotor below: downward force), facing the lower three rotor rings. The rings
    # give 36,979 N/m, 1.362 N*m/rad, 73,957 N/m (Earnshaw: 2 k_r) and -21.18 N, each within 3 %
    # of Table 1 (docs/passive.md). The first rings (2 mm x 2 mm on a 15 mm hub, 1.031 mm gap,
    # foot 21.865 mm) made the free rotor statically unstable: fan-unstable.yaml.
    rotor_stack: {count: 4, inner_radius: 5.762 mm, outer_radius: 6.762 mm, height: 3.7 mm,
                  bottom: 5.334 mm, first: up, alternating: true}
    stator_stack: {count: 3, inner_radius: 7.262 mm, outer_radius: 9.248 mm, height: 3.7 mm,
                  bottom: 5.534 mm, first: up, alternating: true}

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
