"""The paper's fan as a Design built directly (independent of configs/fan.yaml).

Shared by tests/test_actuator.py, test_budget.py and test_plant.py. Values:
Yeh et al. (2015), Table 1 (passive bearings), Table 2 and sec. 4 (active
bearing); coil resistance 2 ohm and current limit 3 A are this project's
stated assumptions (the paper prints neither).
"""

from __future__ import annotations

import dataclasses

import scipy.constants

from ambdesign.model import (
    ActiveBearing,
    Analysis,
    Controller,
    Design,
    PassiveBearing,
    Plant,
    Rotor,
    StatedBearingProperties,
    TransferFunction,
)

#: paper eq. 10: 10 (s/5027 + 1) / ((0.21 s^2 - 100,000)(s/942 + 1)), as printed (sign unknown).
EQ10 = TransferFunction(
    num=(10.0 / 5027.0, 10.0),
    den=(0.21 / 942.0, 0.21, -100_000.0 / 942.0, -100_000.0),
)


def active_bearing(**changes: float) -> ActiveBearing:
    """The paper's active bearing (Table 2, eta = 0.946, z0 = 0.2 mm)."""
    ab = ActiveBearing(
        pole_area_inner=3.14e-4,
        pole_area_outer=7.06e-4,
        turns=300,
        remanence=0.55,
        magnet_thickness=2e-3,
        magnet_mu_r=1.06,
        leakage_factor=0.946,
        nominal_gap=0.2e-3,
        coil_resistance=2.0,
        current_limit=3.0,
        radial_stiffness=1000.0,
        tilt_stiffness=0.01,
    )
    return dataclasses.replace(ab, **changes)


def fan_design(*, plant: Plant | None = None, **active_changes: float) -> Design:
    """The paper's fan with the stated passive bearings of Table 1."""
    rpm = 2 * 3.141592653589793 / 60
    return Design(
        name="fan (test fixture)",
        rotor=Rotor(
            mass=0.2,
            inertia_transverse=3e-4,
            inertia_polar=1.4e-4,
            cg_to_pivot=0.022,
            eccentricity=85e-6,
            rated_speed=4000 * rpm,
            bearing_gap=0.5e-3,
            vibration_limit=0.25e-3,
        ),
        passive_bearings=(
            PassiveBearing("I", StatedBearingProperties(8000.0, 16.62, 26_300.0, 49.44)),
            PassiveBearing("II", StatedBearingProperties(38_000.0, 1.4, 74_400.0, -21.2)),
        ),
        active_bearing=active_bearing(**active_changes),
        controller=Controller(bandwidth=50.0, sample_rate=10_000.0),
        analysis=Analysis(
            speed_min=0.0,
            speed_max=5000 * rpm,
            speed_points=400,
            operating_min=0.0,
            operating_max=4000 * rpm,
        ),
        plant=plant if plant is not None else Plant(source="identified", identified=EQ10),
    )


# --- the paper's force law written out, independent of ambdesign.axial.actuator ---------------------
# Yeh et al. (2015), eq. 6: F(i, z) = A2 (mu0 kappa N i + Br a)^2 / (2 mu0 (z + a)^2 (1 + A2/A1)),
# a = eta l / mu_r; eq. 7 (its linearisation at i = 0): F_b = F(0, z0), k_i = 2 mu0 kappa N F_b / (Br a),
# k_s = 2 F_b / (z0 + a). Tests derive their expected numbers from these lines.

MU0 = scipy.constants.mu_0  # CODATA, as scipy publishes it
G0 = scipy.constants.g  # standard gravity [m/s^2]


def eq6_force(ab: ActiveBearing, i: float, z: float) -> float:
    """Eq. 6: the actuator's downward pull [N] at current i [A] and gap z [m]."""
    a = ab.leakage_factor * ab.magnet_thickness / ab.magnet_mu_r
    mmf = MU0 * ab.current_factor * ab.turns * i + ab.remanence * a
    ratio = ab.pole_area_outer / ab.pole_area_inner
    return ab.pole_area_outer * mmf**2 / (2 * MU0 * (z + a) ** 2 * (1 + ratio))


def eq6_current(ab: ActiveBearing, force: float, z: float) -> float:
    """Eq. 6 solved for the current [A] that pulls ``force`` [N] at gap z [m] (the root with mmf > 0)."""
    a = ab.leakage_factor * ab.magnet_thickness / ab.magnet_mu_r
    c = ab.pole_area_outer / (2 * MU0 * (1 + ab.pole_area_outer / ab.pole_area_inner))
    return float(((z + a) * (force / c) ** 0.5 - ab.remanence * a) / (MU0 * ab.current_factor * ab.turns))


def eq7(ab: ActiveBearing, z: float | None = None) -> tuple[float, float, float]:
    """Eq. 7 at gap z (default z0): (F_b [N], k_i [N/A], k_s [N/m])."""
    z = ab.nominal_gap if z is None else z
    a = ab.leakage_factor * ab.magnet_thickness / ab.magnet_mu_r
    fb = eq6_force(ab, 0.0, z)
    return fb, 2 * MU0 * ab.current_factor * ab.turns * fb / (ab.remanence * a), 2 * fb / (z + a)
