"""The spec schema: pydantic models of the YAML a designer writes.

Field names are the model's (``ambdesign.model``); every physical quantity
is a number in SI or a string with units. ``extra="forbid"`` everywhere:
an unknown key is an error (with a did-you-mean from the loader).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictInt,
    field_validator,
    model_validator,
)

from ambdesign import limits
from ambdesign.spec.quantity import (
    AngularAccelerationGt0,
    AreaGt0,
    Current,
    CurrentGt0,
    DampingGe0,
    FluxDensityGt0,
    Force,
    FrequencyGe0,
    FrequencyGt0,
    InductanceGe0,
    InertiaGt0,
    Length,
    LengthGe0,
    LengthGt0,
    MassGt0,
    NumAny,
    NumGe0Le1,
    NumGe0Lt1,
    NumGe1,
    NumGe1Le100,
    NumGt0,
    NumGt0Le2,
    NumGt0Le100,
    NumGt0Lt1,
    Receptance,
    ResistanceGt0,
    SpeedGe0,
    SpeedGt0,
    Stiffness,
    TiltStiffness,
    TimeGe0,
    TimeGt0,
    TimeGt0Le60,
    TorqueGt0,
    VelocityGe0,
    VoltageGt0,
)
from ambdesign.spec.shaft import DiskSpec, ShaftSectionSpec


class _Section(BaseModel):
    # a docstring under a field is its description (in the JSON Schema and docs/spec.md)
    model_config = ConfigDict(
        extra="forbid", frozen=True, populate_by_name=True, use_attribute_docstrings=True
    )


class UnbalanceSpec(_Section):
    """Mass unbalance: an eccentricity, or an ISO 21940-11 balance grade (e = G / rated speed)."""

    eccentricity: LengthGe0 | None = Field(None, description="Eccentricity e of the CG [m].")
    balance_grade: VelocityGe0 | None = Field(
        None, description="ISO 21940-11 balance grade G as a velocity, e.g. '6.3 mm/s' for G6.3."
    )

    @model_validator(mode="after")
    def _one(self) -> UnbalanceSpec:
        if (self.eccentricity is None) == (self.balance_grade is None):
            raise ValueError(
                "expected exactly one of eccentricity or balance_grade, instead received "
                + ("both" if self.eccentricity is not None else "neither")
            )
        return self


class ClearanceSpec(_Section):
    """A plane where the rotor can touch: a radial air gap, a touchdown bearing, blade tips."""

    name: str = Field(min_length=1, max_length=40, description="Name used in tables and explanations.")
    z: Length = Field(description="Height of the plane above the pivot O (up +).")
    radial: LengthGt0 = Field(description="Radial clearance at the plane: the run-up must not close it.")
    limit: LengthGt0 | None = Field(
        None,
        description="Steady vibration limit at the plane (default: the clearance times "
        "vibration_limit / bearing_gap, half as in the paper).",
    )

    @model_validator(mode="after")
    def _limit(self) -> ClearanceSpec:
        if self.limit is not None and self.limit > self.radial:
            raise ValueError(
                f"expected limit <= radial ({self.radial:g} m), instead received {self.limit:g} m"
            )
        return self


class RotorSpec(_Section):
    """The rigid rotor (paper sec. 2, eq. 1-4)."""

    mass: MassGt0 = Field(description="Rotor mass m.")
    inertia_transverse: InertiaGt0 = Field(description="Transverse inertia I_t about the pivot O.")
    inertia_polar: InertiaGt0 = Field(description="Polar inertia I_a.")
    cg_to_pivot: Length = Field(description="CG to pivot distance L, positive when the CG is above O.")
    unbalance: UnbalanceSpec
    """Mass unbalance of the rotor."""
    rated_speed: SpeedGt0 = Field(description="Rated spin speed.")
    bearing_gap: LengthGt0 = Field(description="Radial bearing clearance.")
    vibration_limit: LengthGt0 | None = Field(
        None, description="Allowed radial amplitude (default half the gap)."
    )
    damping_ratio: NumGe0Lt1 = Field(0.0, description="Modal damping ratio of the whirl modes.")
    model: Literal["fixed-point", "free"] | None = Field(
        None,
        description="Rotor model: default the free rigid rotor when every bearing plane is known "
        "(positions or ring geometry), else the paper's fixed-point model.",
    )
    shaft: list[ShaftSectionSpec] | None = Field(None, min_length=1, max_length=200)
    """Shaft sections from the bottom up, for the bending modes (rigid-body-validity)."""
    shaft_bottom: Length = 0.0
    """Height of the shaft's lower end in the rotor frame (pivot O at 0, up +)."""
    disks: list[DiskSpec] = Field(default_factory=list, max_length=50)
    """Rigid disks on the shaft (needs rotor.shaft)."""
    clearances: list[ClearanceSpec] | None = Field(
        None,
        min_length=1,
        max_length=64,
        description="Planes where the rotor can touch (default: each pair of concentric ring "
        "stacks' radial air gap at both ends of their overlap; bearing_gap at the plane of each "
        "bearing without ring geometry; axially facing rings add none).",
    )

    @model_validator(mode="after")
    def _geometry(self) -> RotorSpec:
        if self.shaft is None and self.disks:
            raise ValueError("expected rotor.shaft with rotor.disks, instead received no shaft")
        return self

    @model_validator(mode="after")
    def _limit(self) -> RotorSpec:
        if self.vibration_limit is not None and self.vibration_limit > self.bearing_gap:
            raise ValueError(
                f"expected vibration_limit <= bearing_gap ({self.bearing_gap:g} m), "
                f"instead received {self.vibration_limit:g} m"
            )
        names = [c.name for c in self.clearances or ()]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(
                f"expected a different name for every clearance, instead received {', '.join(twice)} twice"
            )
        return self

    @model_validator(mode="after")
    def _rigid_body(self) -> RotorSpec:
        """A rigid body's inertias: I_a <= 2 I_t about the centre of mass.

        For an axisymmetric body the perpendicular-axis (triangle) inequality of the principal
        moments, I_z <= I_x + I_y, reads I_a <= 2 I_t,G, with equality for a thin disc; the
        spec's I_t is about the pivot O, so it is transferred to the centre of mass by the
        parallel-axis theorem, I_t,G = I_t - m L^2 (Goldstein, Classical Mechanics, sec. 5.3).
        """
        m, L = self.mass, self.cg_to_pivot
        it_g = self.inertia_transverse - m * L * L
        if not it_g > 0:
            raise ValueError(
                f"inertia_transverse: expected I_t about O above m L^2 = {m * L * L:.4g} kg*m^2 (the "
                f"parallel-axis share of the CG's offset L = {L:g} m), instead received "
                f"{self.inertia_transverse:.4g} kg*m^2: a rigid body cannot have that"
            )
        if self.inertia_polar > 2 * it_g * (1 + 1e-9):
            raise ValueError(
                f"inertia_polar: expected I_a <= 2 I_t about the centre of mass = {2 * it_g:.4g} kg*m^2 "
                f"(I_t about the CG = I_t - m L^2 = {self.inertia_transverse:.4g} - {m * L * L:.4g}; equal "
                f"for a thin disc), instead received {self.inertia_polar:.4g} kg*m^2: no rigid body has it"
            )
        return self


class RunUpSpec(_Section):
    """Run-up: a constant acceleration, or the motor torque (acceleration = torque / I_a)."""

    acceleration: AngularAccelerationGt0 | None = None
    """Constant angular acceleration of the run-up."""
    motor_torque: TorqueGt0 | None = None
    """Net motor torque; the acceleration is torque / polar inertia."""

    @model_validator(mode="after")
    def _one(self) -> RunUpSpec:
        if (self.acceleration is None) == (self.motor_torque is None):
            raise ValueError(
                "expected exactly one of acceleration or motor_torque, instead received "
                + ("both" if self.acceleration is not None else "neither")
            )
        return self


class StatedSpec(_Section):
    """Bearing properties as stated (the paper's Table 1)."""

    radial_stiffness: Stiffness = Field(description="Radial stiffness, positive restoring.")
    tilt_stiffness: TiltStiffness = Field(description="Tilting stiffness about O, positive restoring.")
    axial_instability: Stiffness = Field(description="Axial negative stiffness, positive destabilising.")
    axial_force: Force = Field(description="Axial force on the rotor, positive up.")


Magnetization = Literal["up", "down"]


class RingSpec(_Section):
    """One axially magnetised ring (z = mid-plane in the rotor frame, pivot O at 0, up +)."""

    inner_radius: LengthGe0
    """Inner radius of the ring."""
    outer_radius: LengthGt0
    """Outer radius of the ring."""
    height: LengthGt0
    """Axial height of the ring."""
    z: Length
    """Axial position of the ring's mid-plane in the rotor frame (pivot O at 0, up +)."""
    magnetization: Magnetization
    """Axial magnetisation direction: up or down."""
    remanence: FluxDensityGt0 | None = Field(None, description="Br (default: the bearing's).")
    mu_r: NumGe1Le100 = 1.0
    """Relative permeability of the magnet (1 for the rigid-magnet model)."""

    @model_validator(mode="after")
    def _radii(self) -> RingSpec:
        if self.inner_radius >= self.outer_radius:
            raise ValueError(
                f"expected inner_radius < outer_radius ({self.outer_radius:g} m), "
                f"instead received {self.inner_radius:g} m"
            )
        return self


#: a field's default that validation replaces (typed Any: None is not the field's type, and
#: whether mypy's pydantic plugin accepts a None default there changed between pydantic releases)
_UNSET_UNTIL_VALIDATED: Any = None


class StackSpec(_Section):
    """A stack of identical rings: ``count`` rings centred on ``z`` at ``pitch``.

    ``bottom`` (the lowest ring's lower face) may be given instead of ``z``:
    the stack then keeps its foot when ``count`` changes, as in the paper's
    ring-count study where the housing stack faces the lower rotor rings.
    """

    count: Annotated[StrictInt, Field(ge=1, le=limits.MAX_STACK_COUNT)]
    """Number of rings in the stack."""
    inner_radius: LengthGe0
    """Inner radius of every ring of the stack."""
    outer_radius: LengthGt0
    """Outer radius of every ring of the stack."""
    height: LengthGt0
    """Axial height of every ring of the stack."""
    pitch: LengthGt0 | None = Field(None, description="Centre-to-centre spacing (default: height).")
    # None until validated when ``bottom`` is given; always a float afterwards
    z: Length = Field(
        _UNSET_UNTIL_VALIDATED, description="Axial position of the stack's centre (or give bottom)."
    )
    bottom: Length | None = Field(
        None, description="Axial position of the lowest ring's lower face, instead of z."
    )
    first: Magnetization = Field("up", description="Magnetisation of the lowest ring.")
    alternating: StrictBool = True
    """Whether neighbouring rings alternate their magnetisation."""
    remanence: FluxDensityGt0 | None = None
    """Remanence of the stack's rings (default: the bearing's remanence)."""
    mu_r: NumGe1Le100 = 1.0
    """Relative permeability of the stack's magnets."""

    @model_validator(mode="after")
    def _geometry(self) -> StackSpec:
        if self.inner_radius >= self.outer_radius:
            raise ValueError(
                f"expected inner_radius < outer_radius ({self.outer_radius:g} m), "
                f"instead received {self.inner_radius:g} m"
            )
        if self.pitch is not None and self.pitch < self.height * (1 - 1e-12):
            raise ValueError(
                f"expected pitch >= height ({self.height:g} m) so rings do not overlap, "
                f"instead received {self.pitch:g} m"
            )
        # whether z was given, not whether it is set: pydantic runs this validator again on a
        # validated stack handed to it (spec.variants.VariantBuilder), whose z is then derived
        given_z = "z" in self.model_fields_set
        if given_z == (self.bottom is not None):
            raise ValueError(
                "expected exactly one of z (the stack's centre) or bottom (its lower face), "
                "instead received " + ("both" if given_z else "neither")
            )
        if self.bottom is not None:
            pitch = self.pitch if self.pitch is not None else self.height
            # frozen model: fill the derived centre at validation (the same value when run again)
            object.__setattr__(
                self, "z", self.bottom + self.height / 2 + pitch * (self.count - 1) / 2
            )
        return self


class PassiveBearingSpec(_Section):
    """A passive permanent-magnet bearing: stated properties, ring geometry, or both."""

    name: str = Field(min_length=1, max_length=40)
    """Name of the bearing (referred to by --study and in tables)."""
    stated: StatedSpec | None = None
    """Stiffnesses and force as stated (e.g. the paper's Table 1, finite elements)."""
    remanence: FluxDensityGt0 | None = Field(None, description="Default Br of its rings.")
    rotor_rings: list[RingSpec] = Field(default_factory=list, max_length=limits.MAX_RINGS)
    """Rings on the rotor, one by one."""
    stator_rings: list[RingSpec] = Field(default_factory=list, max_length=limits.MAX_RINGS)
    """Rings on the stator, one by one."""
    rotor_stack: StackSpec | None = None
    """The rotor's rings as a regular stack."""
    stator_stack: StackSpec | None = None
    """The stator's rings as a regular stack."""
    position: Length | None = Field(
        None, description="Axial position of its radial force (free-rotor model)."
    )
    radial_damping: DampingGe0 = 0.0
    """Radial damping of the bearing (eddy currents, air)."""
    use: Literal["stated", "geometry"] | None = Field(
        None,
        description="Properties the analyses use (default: geometry when given, else stated); "
        "the other set is shown beside them.",
    )

    @model_validator(mode="after")
    def _content(self) -> PassiveBearingSpec:
        rotor = bool(self.rotor_rings) or self.rotor_stack is not None
        stator = bool(self.stator_rings) or self.stator_stack is not None
        if rotor != stator:
            raise ValueError(
                "expected both rotor and stator rings (rings or a stack on each side), instead received "
                + ("only rotor rings" if rotor else "only stator rings")
            )
        if not rotor and self.stated is None:
            raise ValueError("expected stated properties or ring geometry, instead received neither")
        if self.use == "geometry" and not rotor:
            raise ValueError("expected ring geometry with use: geometry, instead received none")
        if self.use == "stated" and self.stated is None:
            raise ValueError("expected stated properties with use: stated, instead received none")
        return self


class ActiveBearingSpec(_Section):
    """The active axial bearing (paper sec. 4, eq. 6, Table 2)."""

    pole_area_inner: AreaGt0 = Field(description="A1, inner circular pole face.")
    pole_area_outer: AreaGt0 = Field(description="A2, outer annular pole face.")
    turns: Annotated[StrictInt, Field(ge=1, le=100_000)]
    """Number of coil turns N (Table 2)."""
    remanence: FluxDensityGt0 = Field(description="Thrust-disk magnet Br.")
    magnet_thickness: LengthGt0 = Field(description="Magnet thickness l.")
    magnet_mu_r: NumGe1Le100 = Field(description="Magnet relative permeability.")
    leakage_factor: NumGt0Le2 = Field(1.0, description="eta: l -> eta l (1 = no correction).")
    current_factor: NumGt0Le2 = Field(
        1.0, description="kappa: N i -> kappa N i, an optional second fit correction (1 = none)."
    )
    nominal_gap: LengthGt0 = Field(description="Nominal air gap z0.")
    coil_resistance: ResistanceGt0
    """Coil resistance R."""
    coil_inductance: InductanceGe0 = 0.0
    """Coil inductance L (0: the current follows the command at once)."""
    current_limit: CurrentGt0 = Field(description="Amplifier current limit.")
    current_loop_bandwidth: FrequencyGe0 = Field(
        0.0,
        description="Amplifier current-loop bandwidth when coil_inductance > 0 "
        "(0: the current lags the command with the coil's L/R).",
    )
    supply_voltage: VoltageGt0 | None = None
    """Amplifier supply voltage (limits di/dt with the inductance; none: unlimited)."""
    radial_stiffness: Stiffness = 0.0
    """Radial stiffness the active bearing adds (finite elements, sec. 4.1)."""
    tilt_stiffness: TiltStiffness = 0.0
    """Tilting stiffness the active bearing adds about O."""
    position: Length = 0.0
    """Axial position of the active bearing's plane in the rotor frame."""


#: coefficients (highest power first), or a list of factor polynomials
_Coefs = Annotated[list[float], Field(max_length=limits.MAX_COEFFICIENTS)]
Coefficients = _Coefs | Annotated[list[_Coefs], Field(max_length=limits.MAX_COEFFICIENTS)]


class TransferFunctionSpec(_Section):
    """A transfer function in s: coefficient lists (highest power first), or lists of factors."""

    num: Coefficients
    """Numerator: coefficients in s, highest power first, or a list of factor polynomials."""
    den: Coefficients
    """Denominator: coefficients in s, highest power first, or a list of factor polynomials."""

    @field_validator("num", "den")
    @classmethod
    def _finite(cls, v: Coefficients) -> Coefficients:
        import math

        flat = [x for item in v for x in (item if isinstance(item, list) else [item])]
        if not flat:
            raise ValueError("expected at least one coefficient, instead received an empty list")
        if any(not math.isfinite(x) for x in flat):
            raise ValueError(f"expected finite coefficients, instead received {v!r}")
        if any(isinstance(i, list) for i in v) and not all(isinstance(i, list) for i in v):
            raise ValueError(
                "expected a list of numbers or a list of factor lists, instead received a mixture"
            )
        if all(x == 0 for x in flat):
            raise ValueError(f"expected a non-zero polynomial, instead received {v!r}")
        return v


class StructuralModeSpec(_Section):
    """A structural mode added to the nominal plant: gain w^2 / (s^2 + 2 zeta w s + w^2)."""

    frequency: FrequencyGt0
    """Natural frequency of the mode."""
    damping_ratio: NumGt0Lt1
    """Modal damping ratio."""
    gain: Receptance
    """Static gain of the mode, a receptance ("1e-4 m/A")."""


class PlantSpec(_Section):
    """Which axial plant the controller is designed on."""

    source: Literal["physics", "identified"] = "physics"
    """Design plant: the physics model (eq. 8) or the identified transfer function."""
    identified: TransferFunctionSpec | None = None
    """The identified transfer function (eq. 10 form), coil current [A] to position [m]."""
    structural_modes: list[StructuralModeSpec] = Field(
        default_factory=list, max_length=limits.MAX_STRUCTURAL_MODES
    )
    """Structural modes added to the nominal plant (the modelling error when no FRF is measured)."""

    @model_validator(mode="after")
    def _source(self) -> PlantSpec:
        if self.source == "identified" and self.identified is None:
            raise ValueError("expected plant.identified when source is 'identified', instead received none")
        return self


#: a MATLAB variable name (MATLAB allows 63 characters: namelengthmax)
VariableName = Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_]{0,62}$")]


def _unit_text(value: str | None, kind: str, *, decibel: bool = False) -> str | None:
    """A unit given in the spec for a data file, checked by the spec's unit grammar."""
    from ambdesign.measured.columns import unit_factor

    if value is None:
        return None
    if len(value) > 100:
        raise ValueError(f"expected a unit of at most 100 characters, instead received {len(value):,}")
    unit_factor(value, kind, decibel=decibel)
    return value


class FrfFileSpec(_Section):
    """A measured frequency-response file and how to read it (docs/measured.md)."""

    file: str = Field(description="The file, relative to the spec file.")
    format: Literal["auto", "csv", "uff58", "mat"] = Field(
        "auto", description="auto: by the suffix (.mat: MATLAB; .uff, .unv: UFF dataset 58; else CSV)."
    )
    frequency: VariableName | None = Field(None, description="MATLAB: the frequency variable.")
    frequency_unit: str | None = Field(
        None, description="MATLAB: the frequency variable's unit (Hz, rad/s, rpm); UFF: overrides the label."
    )
    response: VariableName | None = Field(
        None, description="MATLAB: the complex response variable (position per coil current)."
    )
    response_unit: str | None = Field(
        None, description="MATLAB: the response's unit (m/A, um/A); UFF: overrides the labels."
    )
    coherence: VariableName | None = Field(None, description="MATLAB: an optional coherence variable.")
    coherence_min: NumGe0Le1 = Field(
        0.8, description="Points whose coherence is below this are left out (and counted)."
    )
    record: Annotated[StrictInt, Field(ge=1, le=10_000)] | None = Field(
        None, description="UFF: the dataset 58 to read (1-based) when the file holds several."
    )

    @model_validator(mode="before")
    @classmethod
    def _file_name_alone(cls, value: Any) -> Any:
        return {"file": value} if isinstance(value, str) else value

    @field_validator("frequency_unit")
    @classmethod
    def _frequency_unit(cls, v: str | None) -> str | None:
        return _unit_text(v, "frequency")

    @field_validator("response_unit")
    @classmethod
    def _response_unit(cls, v: str | None) -> str | None:
        return _unit_text(v, "receptance")


class ForceFileSpec(_Section):
    """A measured actuator force file and how to read it (docs/measured.md)."""

    file: str = Field(description="The file, relative to the spec file.")
    format: Literal["auto", "csv", "mat"] = Field("auto", description="auto: by the suffix (.mat: MATLAB).")
    current: VariableName | None = Field(None, description="MATLAB: the coil current variable.")
    gap: VariableName | None = Field(None, description="MATLAB: the air gap variable.")
    force: VariableName | None = Field(None, description="MATLAB: the pull variable.")
    current_unit: str | None = Field(None, description="MATLAB: the current's unit (A, mA).")
    gap_unit: str | None = Field(None, description="MATLAB: the gap's unit (mm, um, m).")
    force_unit: str | None = Field(None, description="MATLAB: the pull's unit (N, mN).")
    current_value: Current | None = Field(
        None, description="The one coil current of a curve without a current column or variable."
    )

    @model_validator(mode="before")
    @classmethod
    def _file_name_alone(cls, value: Any) -> Any:
        return {"file": value} if isinstance(value, str) else value

    @field_validator("current_unit")
    @classmethod
    def _current_unit(cls, v: str | None) -> str | None:
        return _unit_text(v, "current")

    @field_validator("gap_unit")
    @classmethod
    def _gap_unit(cls, v: str | None) -> str | None:
        return _unit_text(v, "length")

    @field_validator("force_unit")
    @classmethod
    def _force_unit(cls, v: str | None) -> str | None:
        return _unit_text(v, "force")


class MeasuredSpec(_Section):
    """Measured-data files, relative to the spec file: a file name, or a mapping saying how to read it."""

    # a file name alone is the mapping {file: NAME} (each class's before-validator), so that a
    # mistake inside the mapping is reported once, at its own key, not against both forms
    frf: FrfFileSpec | None = Field(
        None, description="Plant frequency response, a file name or a mapping: CSV with units in its "
        "header, UFF dataset 58 or MATLAB."
    )
    actuator_force: ForceFileSpec | None = Field(
        None, description="Force against gap, a file name or a mapping: CSV with units, or MATLAB; for the "
        "leakage fit."
    )


class SweepSpec(_Section):
    """Bandwidth sweep range."""

    from_: FrequencyGt0 = Field(10.0, alias="from")
    """Lowest designated bandwidth of the sweep."""
    to: FrequencyGt0 = 100.0
    """Highest designated bandwidth of the sweep."""

    @model_validator(mode="after")
    def _order(self) -> SweepSpec:
        if not self.to > self.from_:
            raise ValueError(f"expected to > from ({self.from_:g} Hz), instead received {self.to:g} Hz")
        return self


Matrix = Annotated[
    list[Annotated[list[float], Field(max_length=limits.MAX_STATES)]], Field(max_length=limits.MAX_STATES)
]


class ControllerSpec(_Section):
    """LQG/LTR controller settings (paper sec. 4.2), or a controller the designer already has."""

    type: Literal["ltr", "pid", "tf", "ss"] = Field(
        "ltr", description="ltr: design LQG/LTR; pid, tf, ss: evaluate the given controller "
        "(u = -K y, position [m] in, coil current [A] out)."
    )
    domain: Literal["continuous", "discrete"] = Field(
        "continuous", description="Of a given tf or ss: in s, or in z at sample_rate."
    )
    kp: NumAny = Field(0.0, description="PID proportional gain [A/m].")
    ki: NumAny = Field(0.0, description="PID integral gain [A/(m s)].")
    kd: NumAny = Field(0.0, description="PID derivative gain [A s/m].")
    tf: TimeGe0 = Field(0.0, description="PID derivative filter time constant: kd s / (tf s + 1).")
    num: Coefficients | None = Field(None, description="Given transfer function numerator.")
    den: Coefficients | None = Field(None, description="Given transfer function denominator.")
    A: Matrix | None = Field(None, description="Given state space: A, n x n (type ss).")
    B: Matrix | None = Field(None, description="Given state space: B, n x 1 (type ss).")
    C: Matrix | None = Field(None, description="Given state space: C, 1 x n (type ss).")
    D: Matrix | None = Field(None, description="Given state space: D, 1 x 1 (type ss).")
    bandwidth: FrequencyGt0 | None = Field(None, description="Designated bandwidth f_b (ltr).")
    recovery: NumGt0 | None = Field(None, description="LTR recovery weight q (null: automatic).")
    recovery_error: NumGt0Lt1 = 0.1
    """Target LTR recovery error at crossover when the recovery weight is automatic."""
    sample_rate: FrequencyGt0
    """Sample rate of the digital controller."""
    delay: Annotated[StrictInt, Field(ge=0, le=100)] = Field(
        1, description="Computation delay in whole samples (1: the command is written at the next "
        "interrupt; 0: within the same sample)."
    )
    prewarp: StrictBool = False
    """Tustin discretisation prewarped at the achieved crossover."""
    safety_factor: NumGe1 = 1.0
    """Factor >= 1 on the modelling error |dG| in the small-gain test."""
    sweep: SweepSpec = Field(default_factory=SweepSpec)
    """Range of designated bandwidths for `ambdesign sweep`."""
    sensitivity_zones: Annotated[list[NumGt0], Field(min_length=3, max_length=3)] = Field(
        default_factory=lambda: [3.0, 4.0, 5.0],
        description="ISO 14839-3 peak-sensitivity zone limits A/B, B/C, C/D.",
    )

    @model_validator(mode="after")
    def _given(self) -> ControllerSpec:
        import math

        if self.type == "ltr" and self.bandwidth is None:
            raise ValueError("expected controller.bandwidth for type 'ltr', instead received none")
        if self.type == "pid":
            if self.domain != "continuous":
                raise ValueError("expected a continuous pid (kp, ki, kd, tf in s), instead received "
                                 "domain 'discrete': give a discrete PID as tf or ss")
            if self.kd != 0 and not self.tf > 0:
                raise ValueError(f"expected a derivative filter tf > 0 with kd = {self.kd:g}, "
                                 f"instead received tf = {self.tf!r}")
            if self.kp == 0 and self.ki == 0 and self.kd == 0:
                raise ValueError("expected a non-zero kp, ki or kd, instead received all zero")
        if self.type == "tf" and (self.num is None or self.den is None):
            raise ValueError("expected controller.num and controller.den for type 'tf', instead "
                             "received " + ("no num" if self.num is None else "no den"))
        if self.type == "tf":
            TransferFunctionSpec(num=self.num, den=self.den)  # finite, non-zero, consistent
        if self.type == "ss":
            mats = {"A": self.A, "B": self.B, "C": self.C, "D": self.D}
            missing = [k for k, v in mats.items() if v is None]
            if missing:
                raise ValueError(f"expected controller.{', '.join(missing)} for type 'ss', "
                                 "instead received none")
            for k, v in mats.items():
                if v is None:
                    continue
                if any(len(row) != len(v[0]) for row in v) or not v or not v[0]:
                    raise ValueError(f"expected controller.{k} as a non-empty rectangular list of "
                                     f"rows, instead received {v!r}")
                if any(not math.isfinite(x) for row in v for x in row):
                    raise ValueError(f"expected finite numbers in controller.{k}, instead received {v!r}")
            a, b, c, d = (self.A or [[]]), (self.B or [[]]), (self.C or [[]]), (self.D or [[]])
            n = len(a)
            if (len(a[0]) != n or len(b) != n or len(b[0]) != 1 or len(c) != 1
                    or len(c[0]) != n or len(d) != 1 or len(d[0]) != 1):
                raise ValueError(
                    f"expected a SISO state space (A n x n, B n x 1, C 1 x n, D 1 x 1), instead "
                    f"received A {n} x {len(a[0])}, B {len(b)} x {len(b[0])}, "
                    f"C {len(c)} x {len(c[0])}, D {len(d)} x {len(d[0])}")
        return self

    @model_validator(mode="after")
    def _zones(self) -> ControllerSpec:
        z = self.sensitivity_zones
        if not z[0] < z[1] < z[2]:
            raise ValueError(
                f"expected increasing sensitivity_zones (A/B < B/C < C/D), instead received {z}"
            )
        return self


class LiftOffSpec(_Section):
    """Lift-off simulation settings (paper Figures 11-12)."""

    touchdown_gap: LengthGt0
    """Actuator gap with the rotor resting on its stop, where lift-off starts."""
    time_constant: TimeGt0
    """Time constant of the critically damped reference trajectory."""
    duration: TimeGt0Le60 = 0.5
    """Simulated time."""
    sensor_noise: LengthGe0 = 0.0
    """RMS position-sensor noise."""
    settling_band: NumGt0Lt1 = 0.02
    """Settling band, a fraction of the travel."""


SpeedPair = Annotated[list[SpeedGe0], Field(min_length=2, max_length=2)]
FrequencyPair = Annotated[list[FrequencyGt0], Field(min_length=2, max_length=2)]


class AnalysisSpec(_Section):
    """Analysis options."""

    speed_range: SpeedPair | None = Field(None, description="Default [0, 1.25 x rated].")
    speed_points: Annotated[StrictInt, Field(ge=2, le=limits.MAX_SPEED_POINTS)] = 400
    """Number of speeds of the Campbell diagram and unbalance response."""
    operating_range: SpeedPair | None = Field(None, description="Default [0, rated].")
    harmonics: list[NumGt0Le100] = Field(
        default_factory=lambda: [1.0], max_length=limits.MAX_HARMONICS
    )
    """Excitation orders drawn and checked (1 = once per revolution)."""
    frequency_range: FrequencyPair = Field(default_factory=lambda: [1.0, 10_000.0])
    """Frequency range of the loop analyses [low, high]."""
    frequency_points: Annotated[StrictInt, Field(ge=10, le=limits.MAX_FREQUENCY_POINTS)] = 2000
    """Number of frequencies of the loop analyses."""
    disturbance_speeds: list[SpeedGe0] = Field(
        default_factory=list, max_length=limits.MAX_DISTURBANCE_SPEEDS
    )
    """Spin speeds of the disturbance-rejection analysis (paper Fig. 13)."""

    @field_validator("speed_range", "operating_range", "frequency_range")
    @classmethod
    def _ordered(cls, v: list[float] | None) -> list[float] | None:
        if v is not None and not v[1] > v[0]:
            raise ValueError(f"expected [low, high] with high > low, instead received {v!r}")
        return v


class GateSpec(_Section):
    """Settings of one gate: enable, severity, limit (in the gate's unit), and why."""

    enabled: StrictBool = True
    """false: the gate does not run (it is listed as not run, with the reason)."""
    severity: Literal["error", "warning"] | None = None
    """error (fails the design) or warning (reported only); lowering needs a reason."""
    limit: float | str | None = Field(
        None, description="Limit in the gate's unit (number in SI or string with units)."
    )
    reason: str | None = Field(
        None,
        min_length=3,
        max_length=limits.MAX_TEXT_CHARS,
        description="Why the gate was relaxed or its limit changed.",
    )

    @field_validator("limit", mode="before")
    @classmethod
    def _no_bool(cls, v: Any) -> Any:
        if isinstance(v, bool):
            raise ValueError(f"expected a number or a string with units, instead received {v!r}")
        return v

    @model_validator(mode="after")
    def _reason(self) -> GateSpec:
        # any change of the contract needs its reason, listed for the reviewer: a limit too (in
        # general only the gate knows its default, so a tighter limit cannot be told from a looser)
        relaxed = not self.enabled or self.severity == "warning" or self.limit is not None
        if relaxed and not self.reason:
            raise ValueError(
                "expected a reason when a gate is disabled, lowered to a warning or given a limit, "
                "instead received none"
            )
        return self


class Spec(_Section):
    """An ambdesign design spec."""

    name: str = Field(min_length=1, max_length=200)
    """Name of the design (reports, JSON, JUnit)."""
    rotor: RotorSpec
    """The rotor: mass properties, unbalance, speeds and clearances."""
    runup: RunUpSpec | None = None
    """The run-up from rest to rated speed (without it the run-up gate has no acceleration)."""
    passive_bearings: list[PassiveBearingSpec] = Field(
        default_factory=list, max_length=limits.MAX_PASSIVE_BEARINGS
    )
    """The passive permanent-magnet bearings (radial and tilt axes)."""
    active_bearing: ActiveBearingSpec
    """The active axial bearing: the thrust actuator with its coil (paper sec. 4, eq. 6, Table 2)."""
    plant: PlantSpec = Field(default_factory=PlantSpec)
    """The axial plant the controller is designed on, and its structural modes."""
    measured: MeasuredSpec = Field(default_factory=MeasuredSpec)
    """Measured data files, relative to the spec file."""
    controller: ControllerSpec
    """The LQG/LTR controller of the active bearing (paper sec. 4.2)."""
    liftoff: LiftOffSpec | None = None
    """The lift-off simulation (paper sec. 5; without it the lift-off gates do not run)."""
    analysis: AnalysisSpec = Field(default_factory=AnalysisSpec)
    """Grids and ranges of the analyses."""
    gates: dict[str, GateSpec] = Field(default_factory=dict, max_length=limits.MAX_GATE_ENTRIES)
    """Per-gate settings by gate id (docs/gates.md): enabled, severity, limit, reason."""

    @model_validator(mode="after")
    def _names(self) -> Spec:
        names = [b.name for b in self.passive_bearings]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"expected unique passive bearing names, instead received {dup[0]!r} twice")
        return self
