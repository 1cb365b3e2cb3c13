"""The design model: frozen dataclasses of SI floats and tuples.

This is the only thing calculators see. The spec layer (``ambdesign.spec``)
builds it from YAML; tests build it directly. Nothing here knows about files
or units.

Frame and sign conventions (used by every calculator)
-----------------------------------------------------
- ``z`` is the rotor axis, pointing **up**; the origin is the pivot O, the
  centre of the thrust disk of the active bearing (the paper's Figure 3).
- Axial forces on the rotor are positive **up**.
- ``axial_instability`` (the paper's Table 1 "axial instability") is the
  negative axial stiffness a bearing adds, as a positive number:
  ``dF_z/dz = +axial_instability`` (destabilising).
- Radial and tilting stiffnesses are positive when restoring.
- Angular speeds are rad/s, frequencies Hz (names ``*_hz`` are not used in
  the model: the kind of a field says which).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

Severity = Literal["error", "warning"]


@dataclass(frozen=True)
class Clearance:
    """A plane where the rotor can touch: a radial gap that a radial orbit closes.

    Attributes
    ----------
    name : str
        Name used in tables and explanations (e.g. ``"II"``, ``"blade tips"``).
    z : float
        Height of the plane above the pivot O [m].
    radial : float
        Radial clearance at that plane [m]: the run-up may reach it, not pass it.
    limit : float or None
        Steady vibration limit at the plane [m]; None: the fraction of the
        clearance the rotor's ``vibration_limit`` is of its ``bearing_gap``
        (half, as in the paper's sec. 2).
    """

    name: str
    z: float
    radial: float
    limit: float | None = None


@dataclass(frozen=True)
class Material:
    """An isotropic elastic shaft material.

    Attributes
    ----------
    name : str
        Name shown in tables (``steel``, ``aluminium``, ``titanium`` or ``custom``).
    density : float
        rho [kg/m^3].
    youngs_modulus : float
        E [Pa].
    shear_modulus : float
        G [Pa].
    """

    name: str
    density: float
    youngs_modulus: float
    shear_modulus: float


@dataclass(frozen=True)
class ShaftSection:
    """One axial section of the shaft: a hollow (or solid) circular cylinder.

    Attributes
    ----------
    length : float
        Axial length [m].
    outer_diameter, inner_diameter : float
        Diameters [m] (inner 0: solid).
    material : Material
    """

    length: float
    outer_diameter: float
    inner_diameter: float
    material: Material


@dataclass(frozen=True)
class Disk:
    """A rigid disk (hub, impeller, magnet carrier) on the shaft.

    Attributes
    ----------
    z : float
        Height of its centre of mass in the rotor frame [m] (O at 0, up +).
    mass : float
        [kg].
    inertia_polar : float
        Polar inertia about the spin axis [kg m^2].
    inertia_transverse : float
        Diametral inertia about its own centre of mass [kg m^2].
    """

    z: float
    mass: float
    inertia_polar: float
    inertia_transverse: float


@dataclass(frozen=True)
class RotorGeometry:
    """The rotor as a shaft of sections and rigid disks, for its bending modes.

    Attributes
    ----------
    sections : tuple of ShaftSection
        From the bottom up, end to end.
    bottom : float
        Height of the shaft's lower end in the rotor frame [m].
    disks : tuple of Disk
    """

    sections: tuple[ShaftSection, ...]
    bottom: float = 0.0
    disks: tuple[Disk, ...] = ()

    @property
    def top(self) -> float:
        """Height of the shaft's upper end [m]."""
        return self.bottom + sum(s.length for s in self.sections)


@dataclass(frozen=True)
class Rotor:
    """The rigid rotor.

    Attributes
    ----------
    mass : float
        Rotor mass m [kg].
    inertia_transverse : float
        Transverse inertia I_t about the pivot O [kg m^2] (paper eq. 3-4).
    inertia_polar : float
        Polar (axial) inertia I_a [kg m^2].
    cg_to_pivot : float
        Distance L from the centre of gravity to the pivot O [m]; positive
        when the CG is above O, which gives the paper's ``- m g L`` term.
    eccentricity : float
        Mass unbalance as an eccentricity e [m] (from a balance grade when
        the spec gives one: e = G / Omega_r, ISO 21940-11).
    balance_grade : float or None
        ISO 21940-11 balance grade G [m/s] when the spec states one.
    rated_speed : float
        Rated spin speed Omega_r [rad/s].
    bearing_gap : float
        Radial clearance of the bearings [m].
    vibration_limit : float
        Allowed radial vibration amplitude X [m] (default half the gap).
    damping_ratio : float
        Modal damping ratio applied to every whirl mode (0 = undamped).
    model : {"auto", "fixed-point", "free"}
        Rotor model (``ambdesign.rotor.rigid``): ``auto`` takes the free rigid
        rotor whenever every bearing plane is known (stated positions or ring
        geometry), else the paper's fixed-point model.
    clearances : tuple of Clearance or None
        Where the rotor can touch (``rotor.clearances``); None: the defaults of
        :func:`ambdesign.rotor.clearance.clearances` (the radial air gaps of
        concentric ring stacks, ``bearing_gap`` at the other bearings' planes).
    geometry : RotorGeometry or None
        Shaft sections and disks (``rotor.shaft``, ``rotor.disks``), for the
        bending modes (:mod:`ambdesign.rotor.bending`); None when not given.
    """

    mass: float
    inertia_transverse: float
    inertia_polar: float
    cg_to_pivot: float
    eccentricity: float
    rated_speed: float
    bearing_gap: float
    vibration_limit: float
    balance_grade: float | None = None
    damping_ratio: float = 0.0
    model: Literal["auto", "fixed-point", "free"] = "auto"
    clearances: tuple[Clearance, ...] | None = None
    geometry: RotorGeometry | None = None


@dataclass(frozen=True)
class Ring:
    """One axially magnetised permanent-magnet ring (a disc when inner_radius = 0).

    Attributes
    ----------
    inner_radius, outer_radius : float
        Radii [m].
    height : float
        Axial height [m].
    z : float
        Axial position of the ring's mid-plane in the rotor frame [m] (O at 0, up +).
    polarization : float
        Signed remanence along +z [T]: +Br magnetised up, -Br down.
    mu_r : float
        Relative permeability of the magnet (1.0 for the rigid-magnet model).
    """

    inner_radius: float
    outer_radius: float
    height: float
    z: float
    polarization: float
    mu_r: float = 1.0


@dataclass(frozen=True)
class StatedBearingProperties:
    """Bearing properties as stated by the designer (the paper's Table 1 style).

    Attributes
    ----------
    radial_stiffness : float
        k_r [N/m], positive restoring.
    tilt_stiffness : float
        k_t about the pivot O [N m/rad], positive restoring.
    axial_instability : float
        k_p [N/m], positive destabilising (dF_z/dz = +k_p).
    axial_force : float
        Axial force on the rotor at the nominal pose [N], positive up.
    """

    radial_stiffness: float
    tilt_stiffness: float
    axial_instability: float
    axial_force: float


@dataclass(frozen=True)
class PassiveBearing:
    """A passive permanent-magnet ring bearing.

    Either ``stated`` or the ring geometry (``rotor_rings`` and
    ``stator_rings``) or both; when geometry is given the calculators use it
    and the report shows the difference from the stated values.

    Attributes
    ----------
    name : str
        Name used in tables (e.g. ``"I"``).
    stated : StatedBearingProperties or None
        Stated properties.
    rotor_rings, stator_rings : tuple of Ring
        Ring geometry (empty when not given).
    position : float or None
        Axial position of the bearing's radial-force plane in the rotor frame
        [m]; when every radial bearing has one, the general free rigid rotor
        is assembled.
    radial_damping : float
        Radial damping [N s/m] (0 when not given).
    use : {"auto", "stated", "geometry"}
        Which properties the analyses use: ``auto`` takes the geometry when
        given, else the stated values; ``stated`` keeps the stated values even
        with geometry given (the geometry is then computed for comparison only).
    """

    name: str
    stated: StatedBearingProperties | None = None
    rotor_rings: tuple[Ring, ...] = ()
    stator_rings: tuple[Ring, ...] = ()
    position: float | None = None
    radial_damping: float = 0.0
    use: Literal["auto", "stated", "geometry"] = "auto"

    @property
    def has_geometry(self) -> bool:
        """True when ring geometry is given."""
        return bool(self.rotor_rings) and bool(self.stator_rings)


@dataclass(frozen=True)
class ActiveBearing:
    """The active axial bearing (annular electromagnet + thrust-disk magnet).

    Force law: the paper's eq. 6 with the leakage factor eta (l -> eta l).
    The bearing pulls the rotor **down** only; its gap grows when the rotor
    moves up.

    Attributes
    ----------
    pole_area_inner, pole_area_outer : float
        A1 (circular inner pole) and A2 (annular outer pole) [m^2].
    turns : int
        Coil turns N.
    remanence : float
        Thrust-disk magnet remanence Br [T].
    magnet_thickness : float
        l [m].
    magnet_mu_r : float
        Relative permeability mu_r of the magnet.
    leakage_factor : float
        eta (1 = no leakage correction).
    nominal_gap : float
        z0 [m].
    coil_resistance : float
        R [ohm].
    coil_inductance : float
        L_coil [H] (0 = current-driven, no coil dynamics).
    current_limit : float
        Amplifier current limit [A] (symmetric).
    supply_voltage : float or None
        Amplifier voltage limit [V] when known.
    radial_stiffness : float
        Radial stiffness the bearing adds [N/m].
    tilt_stiffness : float
        Tilting stiffness it adds about O [N m/rad].
    position : float or None
        Axial position of its radial-force plane [m] (O at 0).
    current_factor : float
        kappa: the coil's effective ampere-turns are kappa N i (1 = no
        correction); the optional second correction of the force fit
        (``ambdesign.axial.actuator.fit_force``), for coil flux leakage.
    current_loop_bandwidth : float
        Amplifier current-loop bandwidth [Hz] when ``coil_inductance > 0``;
        0 = voltage-mode drive, the current lags the command with the coil's
        L/R (``ambdesign.timedomain.liftoff``).
    """

    pole_area_inner: float
    pole_area_outer: float
    turns: int
    remanence: float
    magnet_thickness: float
    magnet_mu_r: float
    leakage_factor: float
    nominal_gap: float
    coil_resistance: float
    current_limit: float
    radial_stiffness: float = 0.0
    tilt_stiffness: float = 0.0
    coil_inductance: float = 0.0
    supply_voltage: float | None = None
    position: float | None = 0.0
    current_factor: float = 1.0
    current_loop_bandwidth: float = 0.0


@dataclass(frozen=True)
class TransferFunction:
    """A SISO rational transfer function, coefficients highest power first.

    Attributes
    ----------
    num, den : tuple of float
        Numerator and denominator coefficients in s (SI: output m per input A).
    """

    num: tuple[float, ...]
    den: tuple[float, ...]


@dataclass(frozen=True)
class StructuralMode:
    """A structural mode added to the nominal plant to study modelling error.

    The mode contributes ``gain * w^2 / (s^2 + 2 zeta w s + w^2)`` [m/A] to
    the "true" plant (w = 2 pi frequency).

    Attributes
    ----------
    frequency : float
        Natural frequency [Hz].
    damping_ratio : float
        zeta.
    gain : float
        Static gain of the mode [m/A] (signed).
    """

    frequency: float
    damping_ratio: float
    gain: float


@dataclass(frozen=True)
class Plant:
    """Which axial plant the controller is designed on.

    Attributes
    ----------
    source : {"physics", "identified"}
        ``physics``: eq. 8 from the actuator and passive stiffnesses;
        ``identified``: the transfer function ``identified`` (the paper's eq. 10).
    identified : TransferFunction or None
        Identified model, output position [m] per coil current [A].
    structural_modes : tuple of StructuralMode
        Modes for a modelling-error study before measurements exist.
    """

    source: Literal["physics", "identified"] = "physics"
    identified: TransferFunction | None = None
    structural_modes: tuple[StructuralMode, ...] = ()


@dataclass(frozen=True)
class FrfFile:
    """How to read a measured frequency-response file (docs/spec.md, ``measured.frf``).

    Attributes
    ----------
    format : {"auto", "csv", "uff58", "mat"}
        File format; ``auto``: by the file's suffix (``.mat``, ``.uff``/``.unv``, else CSV).
    frequency, response, coherence : str or None
        MATLAB variable names (``response`` complex; ``coherence`` optional).
    frequency_unit, response_unit : str or None
        Units of a MATLAB file's variables, or of a UFF record without unit
        labels (they take precedence over the labels); validated spec text.
    coherence_min : float
        Points whose coherence is below this are left out [-].
    record : int or None
        The 1-based dataset 58 of a UFF file with several.
    """

    format: Literal["auto", "csv", "uff58", "mat"] = "auto"
    frequency: str | None = None
    frequency_unit: str | None = None
    response: str | None = None
    response_unit: str | None = None
    coherence: str | None = None
    coherence_min: float = 0.8
    record: int | None = None


@dataclass(frozen=True)
class ForceFile:
    """How to read a measured actuator force file (docs/spec.md, ``measured.actuator_force``).

    Attributes
    ----------
    format : {"auto", "csv", "mat"}
        File format; ``auto``: by the file's suffix (``.mat``, else CSV).
    current, gap, force : str or None
        MATLAB variable names.
    current_unit, gap_unit, force_unit : str or None
        Units of a MATLAB file's variables (validated spec text).
    current_value : float or None
        The one coil current of a force-against-gap curve that has no current
        column or variable [A].
    """

    format: Literal["auto", "csv", "mat"] = "auto"
    current: str | None = None
    gap: str | None = None
    force: str | None = None
    current_unit: str | None = None
    gap_unit: str | None = None
    force_unit: str | None = None
    current_value: float | None = None


@dataclass(frozen=True)
class MeasuredData:
    """Paths of measured-data files, resolved against the spec's folder, and how to read them.

    Attributes
    ----------
    frf : str or None
        Measured plant frequency response (CSV with units in its header, UFF
        dataset 58, or MATLAB; :mod:`ambdesign.measured.frf`).
    actuator_force : str or None
        Force against gap, for one or several currents (CSV with units, or
        MATLAB), for the leakage fit (:mod:`ambdesign.measured.force`).
    quote_content : bool
        Whether messages about these files may quote a short excerpt of them:
        false when a file lies outside the spec's folder (read only with
        ``--allow-data-outside``; docs/security.md).
    frf_file : FrfFile
        How to read ``frf``.
    actuator_force_file : ForceFile
        How to read ``actuator_force``.
    """

    frf: str | None = None
    actuator_force: str | None = None
    quote_content: bool = True
    frf_file: FrfFile = field(default_factory=FrfFile)
    actuator_force_file: ForceFile = field(default_factory=ForceFile)


@dataclass(frozen=True)
class GivenController:
    """A controller the designer already has, evaluated instead of the LQG/LTR design.

    Used as ``u = -K y`` (input rotor position [m], output coil current [A]),
    the project's sign convention (:mod:`ambdesign.axial.plant`).

    Attributes
    ----------
    form : {"pid", "tf", "ss"}
        ``pid``: ``K(s) = kp + ki / s + kd s / (tf s + 1)``; ``tf``: ``num / den``;
        ``ss``: ``(A, B, C, D)``.
    domain : {"continuous", "discrete"}
        ``discrete``: ``tf`` in z (highest power first) or ``ss`` at the
        controller's sample time (not for ``pid``).
    kp, ki, kd : float
        [A/m], [A/(m s)], [A s/m].
    tf : float
        Derivative filter time constant [s] (> 0 when ``kd != 0``).
    num, den : tuple of float
        Coefficients, highest power first.
    A, B, C, D : tuple of tuple of float
        State-space matrices (SISO).
    """

    form: Literal["pid", "tf", "ss"]
    domain: Literal["continuous", "discrete"] = "continuous"
    kp: float = 0.0
    ki: float = 0.0
    kd: float = 0.0
    tf: float = 0.0
    num: tuple[float, ...] = ()
    den: tuple[float, ...] = ()
    A: tuple[tuple[float, ...], ...] = ()
    B: tuple[tuple[float, ...], ...] = ()
    C: tuple[tuple[float, ...], ...] = ()
    D: tuple[tuple[float, ...], ...] = ()


@dataclass(frozen=True)
class Controller:
    """The LQG/LTR controller settings.

    Attributes
    ----------
    bandwidth : float
        Designated bandwidth f_b [Hz]; mu = 1 / (2 pi f_b)^2.
    recovery : float or None
        LTR recovery weight q (None = smallest meeting ``recovery_error``).
    recovery_error : float
        Largest allowed recovery error at crossover (relative) for the automatic q.
    sample_rate : float
        Controller sample rate [Hz].
    prewarp : bool
        Prewarp the Tustin discretisation at the crossover.
    safety_factor : float
        Factor (>= 1) on the modelling error in the small-gain test.
    sweep_from, sweep_to : float
        Bandwidth sweep range [Hz].
    sensitivity_zones : tuple of float
        ISO 14839-3 peak-sensitivity zone limits A/B, B/C, C/D (ratios).
    delay : int
        Computation delay of the DSP loop [whole samples]: 1 = the command computed
        from one sample is written at the next interrupt; 0 = within the same sample.
    type : {"ltr", "pid", "tf", "ss"}
        ``ltr``: design the LQG/LTR controller (``bandwidth`` is then its f_b);
        otherwise evaluate ``given``.
    given : GivenController or None
        The designer's controller when ``type`` is not ``ltr``.
    """

    bandwidth: float
    sample_rate: float
    recovery: float | None = None
    recovery_error: float = 0.1
    prewarp: bool = False
    safety_factor: float = 1.0
    sweep_from: float = 10.0
    sweep_to: float = 100.0
    sensitivity_zones: tuple[float, float, float] = (3.0, 4.0, 5.0)
    delay: int = 1
    type: Literal["ltr", "pid", "tf", "ss"] = "ltr"
    given: GivenController | None = None


@dataclass(frozen=True)
class LiftOff:
    """Lift-off simulation settings (the paper's Figures 11-12).

    Attributes
    ----------
    touchdown_gap : float
        Actuator gap when the rotor rests on its touchdown stop [m].
    time_constant : float
        Time constant tau of the critically damped reference
        z_ref(t) = z_end + (z_start - z_end)(1 + t/tau) exp(-t/tau) [s].
    duration : float
        Simulated time [s].
    sensor_noise : float
        Standard deviation of position-sensor noise [m].
    settling_band : float
        Settling band as a fraction of the travel.
    """

    touchdown_gap: float
    time_constant: float
    duration: float = 0.5
    sensor_noise: float = 0.0
    settling_band: float = 0.02


@dataclass(frozen=True)
class RunUp:
    """Run-up settings: constant angular acceleration, or motor torque / I_a.

    Attributes
    ----------
    acceleration : float or None
        Spin acceleration [rad/s^2].
    motor_torque : float or None
        Net motor torque [N m] (acceleration = torque / I_a).
    """

    acceleration: float | None = None
    motor_torque: float | None = None


@dataclass(frozen=True)
class Analysis:
    """Analysis options.

    Attributes
    ----------
    speed_min, speed_max : float
        Speed range of the Campbell diagram and responses [rad/s]
        (``speed_max`` defaults to 1.25 x rated).
    speed_points : int
        Number of speeds.
    harmonics : tuple of float
        Excitation orders drawn on the Campbell diagram (1 = synchronous).
    operating_min, operating_max : float
        Operating speed range [rad/s] for separation margins.
    frequency_min, frequency_max : float
        Frequency range of frequency responses [Hz].
    frequency_points : int
        Number of frequencies.
    disturbance_speeds : tuple of float
        Spin speeds for disturbance rejection [rad/s] (paper: 0, 2000, 4000 rpm).
    """

    speed_min: float
    speed_max: float
    speed_points: int
    operating_min: float
    operating_max: float
    harmonics: tuple[float, ...] = (1.0,)
    frequency_min: float = 1.0
    frequency_max: float = 10_000.0
    frequency_points: int = 2000
    disturbance_speeds: tuple[float, ...] = ()


@dataclass(frozen=True)
class GateConfig:
    """User settings of one gate.

    Attributes
    ----------
    enabled : bool
        Evaluate the gate.
    severity : {"error", "warning"} or None
        Override of the default severity.
    limit : float or None
        Override of the default limit (SI, the gate's unit).
    reason : str or None
        Why the gate was relaxed (required when severity is lowered or it is disabled).
    """

    enabled: bool = True
    severity: Severity | None = None
    limit: float | None = None
    reason: str | None = None


@dataclass(frozen=True)
class Design:
    """A complete design: everything the calculators may read.

    Attributes
    ----------
    name : str
        Design name.
    rotor : Rotor
    passive_bearings : tuple of PassiveBearing
    active_bearing : ActiveBearing
    plant : Plant
    controller : Controller
    measured : MeasuredData
    analysis : Analysis
    liftoff : LiftOff or None
    runup : RunUp or None
    gates : dict of str to GateConfig
        Per-gate settings keyed by gate id (a mapping; treat as read-only).
    source : str
        Where the design came from (spec path), for reports only.
    """

    name: str
    rotor: Rotor
    passive_bearings: tuple[PassiveBearing, ...]
    active_bearing: ActiveBearing
    controller: Controller
    analysis: Analysis
    plant: Plant = field(default_factory=Plant)
    measured: MeasuredData = field(default_factory=MeasuredData)
    liftoff: LiftOff | None = None
    runup: RunUp | None = None
    gates: dict[str, GateConfig] = field(default_factory=dict)
    source: str = ""
