"""The two time integrators against the exact solution of a linear loop, and their order (issue 17, item 3).

Lift-off (ambdesign.timedomain.integrator, classical RK4, Butcher 2016 sec. 23):
on a linear force law, without stops, limits or noise, the closed loop is
``s' = M s``. RK4 applied to it is exactly the matrix recursion
``s_{k+1} = R(h M) s_k`` with ``R(X) = I + X + X^2/2 + X^3/6 + X^4/24``
(the degree-4 Taylor polynomial of exp), so the integrator must reproduce
that recursion to rounding; and its error against ``expm(M t)`` (the exact
solution, scipy.linalg.expm) must fall 2^4 = 16-fold when the step halves.
With a sampled controller the exact discrete solution is the zero-order-hold
map ``expm([[A, b], [0, 0]] Ts)`` of the rotor (and coil) over a sample.

Run-up (ambdesign.rotor.runup, exponential integrator, Hochbruck and
Ostermann 2010 sec. 2): at constant speed each step is exact, so the result
must equal ``expm`` of the forced system written from the real 4-DOF matrices
``M q'' + (D + W G) q' + K q = f`` (rigid.RotorModel.real_matrices); on a speed
ramp the matrix is frozen at each step's mid speed, a second-order method:
its error against a DOP853 solution of the real equations falls 4-fold per
halving of the step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from ambdesign.lti import StateSpace
from ambdesign.timedomain import integrator
from ambdesign.timedomain.integrator import Amplifier, AxialDynamics
from runup_reference import ramp_rhs

# --- the lift-off integrator on a linear loop ---------------------------------------------------

MASS = 0.2  # [kg]
K_OPEN = 4.0e4  # k_p + k_s [N/m]: the open-loop instability
K_P, K_S = 1.0e4, 3.0e4  # passive instability and actuator negative stiffness [N/m]
K_I = 16.0  # current gain [N/A]
G0 = 1.0e-3  # nominal gap [m]
#: weight, bias pull and passive force balance exactly at zero current: F_p - W - F_b = 12 - 2 - 10 = 0
DYNAMICS = AxialDynamics(mass=MASS, weight=2.0, passive_force=12.0, passive_instability=K_P, nominal_gap=G0)
RATE = 2000.0  # coil rate w_a + R/L [1/s] of the inductive variant
R_COIL = 2.0  # [ohm]
L_COIL = R_COIL / RATE  # [H]: with w_a = 0 the coil rate is R/L


def linear_pull(current: np.ndarray, gap: np.ndarray) -> np.ndarray:
    """F_b + k_i i - k_s (g - z0) [N] (the paper's eq. 7 form)."""
    return 10.0 + K_I * np.asarray(current) - K_S * (np.asarray(gap) - G0)


def continuous_controller() -> StateSpace:
    """u = K(s) e with K(s) = -(P + Dd s / (tau s + 1)): a filtered PD (net stiffness 4e4 N/m, zeta ~ 0.5)."""
    p, dd, tau = 5000.0, 5.6, 1.0e-4
    return StateSpace([[-1.0 / tau]], [[1.0]], [[dd / tau**2]], [[-(p + dd / tau)]])


def discrete_controller(ts: float) -> StateSpace:
    """u_k = -(P e_k + Dd (e_k - e_{k-1}) / Ts): state x_k = e_{k-1}."""
    p, dd = 5000.0, 5.6
    return StateSpace([[0.0]], [[1.0]], [[dd / ts]], [[-(p + dd / ts)]], dt=ts)


def amplifier(inductive: bool) -> Amplifier:
    if inductive:
        return Amplifier(current_limit=1e9, coil_resistance=R_COIL, coil_inductance=L_COIL)
    return Amplifier(current_limit=1e9)


def continuous_matrix(K: StateSpace, inductive: bool) -> np.ndarray:
    """M of the continuous closed loop, state [z, v, x_K..., (i_coil)] (module docstring of integrator)."""
    n = K.order
    size = 2 + n + int(inductive)
    M = np.zeros((size, size))
    # command i_cmd = -(C x + D z); the force sees the command, or the coil current
    cmd = np.zeros(size)
    cmd[0] = -K.D[0, 0]
    cmd[2 : 2 + n] = -K.C[0]
    force_current = np.eye(size)[-1] if inductive else cmd
    M[0, 1] = 1.0
    M[1] = -K_I * force_current / MASS
    M[1, 0] += K_OPEN / MASS
    M[2 : 2 + n, 2 : 2 + n] = K.A
    M[2 : 2 + n, 0] = K.B[:, 0]
    if inductive:
        M[-1] = RATE * cmd
        M[-1, -1] -= RATE
    return M


def rk4_map(X: np.ndarray) -> np.ndarray:
    """R(X) = sum_{k<=4} X^k / k!: one classical RK4 step of s' = M s with X = h M."""
    out, term = np.eye(len(X)), np.eye(len(X))
    for k in range(1, 5):
        term = term @ X / k
        out = out + term
    return out


def run_continuous(K: StateSpace, inductive: bool, step: float, duration: float, x0: np.ndarray):  # type: ignore[no-untyped-def]
    """Simulate with the RK4 step equal to the record period (one sub-step per record)."""
    r = integrator.simulate_axial(
        DYNAMICS, linear_pull, K, amplifier(inductive), start_gap=G0, target_gap=G0, time_constant=0.0,
        duration=duration, record_rate=1.0 / step, controller_state=x0,
    )
    assert r.step == pytest.approx(step, rel=1e-12)  # one RK4 step per recorded sample
    return r


X0 = np.array([2.0e-10])  # controller state: a ~0.1 A kick of the command [A / (A s/m ...)]


@pytest.mark.parametrize("inductive", [False, True], ids=["current-driven", "coil"])
def test_continuous_liftoff_is_the_rk4_recursion_of_the_linear_loop(inductive: bool) -> None:
    K = continuous_controller()
    M = continuous_matrix(K, inductive)
    assert np.max(np.linalg.eigvals(M).real) < 0  # a stable loop (a sanity check of the test's numbers)
    h = 1.0e-5
    r = run_continuous(K, inductive, h, 0.01, X0)
    s = np.zeros(len(M))
    s[2] = X0[0]
    R = rk4_map(h * M)
    expected = np.empty(len(r.time))
    for k in range(len(r.time)):
        expected[k] = s[0]
        s = R @ s
    scale = np.max(np.abs(expected))
    assert scale > 1e-8  # the kick moves the rotor
    np.testing.assert_allclose(r.gap - G0, expected, rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("inductive", [False, True], ids=["current-driven", "coil"])
def test_continuous_liftoff_converges_at_fourth_order(inductive: bool) -> None:
    K = continuous_controller()
    M = continuous_matrix(K, inductive)
    s0 = np.zeros(len(M))
    s0[2] = X0[0]
    t_end, coarse = 4.0e-3, 2.0e-5
    t = np.arange(round(t_end / coarse) + 1) * coarse  # times on every grid
    exact = np.array([(expm(M * tk) @ s0)[0] for tk in t])
    errors = []
    for h in (coarse, coarse / 2, coarse / 4):
        r = run_continuous(K, inductive, h, t_end + 2 * h, X0)
        every = round(coarse / h)
        got = r.gap[: len(t) * every : every] - G0
        errors.append(np.max(np.abs(got - exact)) / np.max(np.abs(exact)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(orders, 4.0, atol=0.3)
    assert errors[-1] < 1e-6


def discrete_maps(K: StateSpace, inductive: bool, ts: float, n_sub: int) -> tuple[np.ndarray, np.ndarray]:
    """(exact, RK4) maps of the rotor (and coil) over one sample with the current command held.

    State [z, v, (i_coil), i_hold]; i_hold' = 0.
    """
    size = 3 + int(inductive)
    A = np.zeros((size, size))
    A[0, 1] = 1.0
    A[1, 0] = K_OPEN / MASS
    A[1, 2] = -K_I / MASS  # the force sees the coil current (inductive) or the held command
    if inductive:
        A[2, 2], A[2, 3] = -RATE, RATE
    return expm(A * ts), np.linalg.matrix_power(rk4_map(A * ts / n_sub), n_sub)


def run_discrete(K: StateSpace, inductive: bool, rotor_map: np.ndarray, n: int, x0: np.ndarray) -> np.ndarray:
    """Gap deviation at the sample instants of the sampled loop with the given rotor map."""
    z = np.zeros(len(rotor_map))
    x = x0.copy()
    out = np.empty(n)
    for k in range(n):
        out[k] = z[0]
        e = z[0]
        u = float(K.C[0] @ x) + K.D[0, 0] * e
        x = K.A @ x + K.B[:, 0] * e
        z[-1] = -u  # the held command
        if not inductive:
            z[2] = z[-1]
        z = rotor_map @ z
    return out


def simulate_discrete(K: StateSpace, inductive: bool, n_sub: int, n: int, *, x0: np.ndarray,
                      monkeypatch: pytest.MonkeyPatch) -> np.ndarray:
    # the step rule gives one sub-step per sample here; a smaller largest step forces n_sub
    monkeypatch.setattr(integrator, "_MAX_STEP", K.dt / n_sub * (1 + 1e-9))
    monkeypatch.setattr(integrator, "_STEP_FRACTION", math.inf)
    r = integrator.simulate_axial(
        DYNAMICS, linear_pull, K, amplifier(inductive), start_gap=G0, target_gap=G0, time_constant=0.0,
        duration=n * K.dt, controller_state=x0,
    )
    assert r.step == pytest.approx(K.dt / n_sub, rel=1e-12)
    return np.asarray(r.gap - G0)


X0_D = np.array([1.0e-5])  # e_{-1}: as if the rotor had been 10 um off a sample ago [m]


@pytest.mark.parametrize("inductive", [False, True], ids=["current-driven", "coil"])
@pytest.mark.parametrize("n_sub", [1, 3])
def test_sampled_liftoff_is_the_rk4_recursion(
    inductive: bool, n_sub: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    ts, n = 1.0e-4, 300
    K = discrete_controller(ts)
    exact, rk4 = discrete_maps(K, inductive, ts, n_sub)
    expected = run_discrete(K, inductive, rk4, n, X0_D)
    # the sampled loop with the exact hold map is stable (a sanity check of the test's numbers)
    assert np.max(np.abs(run_discrete(K, inductive, exact, n, X0_D)[-50:])) < 0.1 * np.max(np.abs(expected))
    got = simulate_discrete(K, inductive, n_sub, n, x0=X0_D, monkeypatch=monkeypatch)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10 * np.max(np.abs(expected)))


@pytest.mark.parametrize("inductive", [False, True], ids=["current-driven", "coil"])
def test_sampled_liftoff_converges_at_fourth_order_to_the_zero_order_hold(
    inductive: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    ts, n = 2.0e-4, 60
    K = discrete_controller(ts)
    exact, _ = discrete_maps(K, inductive, ts, 1)
    reference = run_discrete(K, inductive, exact, n, X0_D)
    errors = []
    for n_sub in (1, 2, 4):
        got = simulate_discrete(K, inductive, n_sub, n, x0=X0_D, monkeypatch=monkeypatch)
        errors.append(np.max(np.abs(got - reference)) / np.max(np.abs(reference)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(orders, 4.0, atol=0.3)


# --- the run-up integrator -------------------------------------------------------------------------


def _fan_model(fan_design):  # type: ignore[no-untyped-def]
    from ambdesign.magnets.bearings import totals
    from ambdesign.rotor.rigid import assemble

    return assemble(fan_design, totals(fan_design))


def _first_order(model, speed: float) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    """(A, minv) of the real equations at a constant speed, state [q, q']."""
    M, G, D, K = model.real_matrices()
    minv = np.linalg.inv(M)
    A = np.block([[np.zeros((4, 4)), np.eye(4)], [-minv @ K, -minv @ (D + speed * G)]])
    return A, minv


def _real_forced(model, fan_design, speed: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Generator of the real forced motion at a constant speed: state [q, q', c, s], c + j s = e^{j W t}.

    The unbalance force is the one of tests/test_runup.py's RK45 reference: f_x = m e W^2 cos(W t),
    f_y = m e W^2 sin(W t), f = [f_x, f_y, -L f_y, L f_x] (moments of the force at the centre of
    mass about the pivot).
    """
    r = fan_design.rotor
    me, L = r.mass * r.eccentricity, r.cg_to_pivot
    A, minv = _first_order(model, speed)
    big = np.zeros((10, 10))
    big[:8, :8] = A
    w2 = me * speed**2
    f_of_cs = np.array([[w2, 0.0], [0.0, w2], [0.0, -L * w2], [L * w2, 0.0]])  # f = F [c, s]
    big[4:8, 8:10] = minv @ f_of_cs
    big[8, 9], big[9, 8] = -speed, speed
    return big


def test_runup_integrator_is_exact_at_constant_speed(fan_design) -> None:  # type: ignore[no-untyped-def]
    """At a constant speed the exponential integrator must equal expm of the forced linear system."""
    from ambdesign.rotor import runup

    model = _fan_model(fan_design)
    speed = 0.8 * fan_design.rotor.rated_speed
    traj = runup.constant_speed(model, speed, 0.3, steps=300)
    big = _real_forced(model, fan_design, speed)
    s0 = np.zeros(10)
    s0[8] = 1.0  # cos(0) = 1, sin(0) = 0; the rotor at rest
    L = fan_design.rotor.cg_to_pivot
    rows = range(0, 300, 15)
    q = np.array([(expm(big * traj.time[0, k]) @ s0)[:4] for k in rows])
    u_r = q[:, 0] + 1j * q[:, 1]
    u_cg = u_r + L * (q[:, 3] - 1j * q[:, 2])  # the centre of mass (tests/test_runup.py)
    got = traj.u[0, list(rows)]
    scale = np.max(np.abs(u_r))
    np.testing.assert_allclose(got[:, 0], u_r, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(got[:, 0] + L * got[:, 1], u_cg, rtol=0, atol=1e-9 * np.max(np.abs(u_cg)))


def _ramp_reference(model, fan_design, alpha: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """[u_r, u_phi] at the end of the ramp from DOP853 on the real 4-DOF equations (rtol 1e-12).

    The equations of tests/runup_reference.py (also tests/test_runup.py's RK45 reference).
    """
    r = fan_design.rotor
    rhs = ramp_rhs(model, r, alpha)

    t_end = r.rated_speed / alpha
    sol = solve_ivp(rhs, (0, t_end), np.zeros(8), method="DOP853", rtol=1e-12, atol=1e-16)
    x, y, tx, ty = sol.y[:4, -1]
    return np.array([x + 1j * y, ty - 1j * tx])


def test_runup_ramp_converges_at_second_order(fan_design) -> None:  # type: ignore[no-untyped-def]
    """The matrix frozen at each step's mid speed: the error at the ramp's end falls 4-fold per halving."""
    from ambdesign.rotor import runup

    model = _fan_model(fan_design)
    alpha, rated = 3000.0, fan_design.rotor.rated_speed
    reference = _ramp_reference(model, fan_design, alpha)
    L = fan_design.rotor.cg_to_pivot
    errors = []
    for steps in (100, 200, 400):
        pl = runup.plan(model, rated, steps=steps, dwell=(0.01, 1))
        traj = runup.simulate(pl, np.array([alpha]))
        assert traj.time[0, steps - 1] == pytest.approx(rated / alpha, rel=1e-12)
        u = traj.u[0, steps - 1]
        cg, cg_ref = u[0] + L * u[1], reference[0] + L * reference[1]  # the centre of mass
        errors.append(abs(cg - cg_ref) / abs(cg_ref))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(orders, 2.0, atol=0.25)
    assert errors[-1] < 1e-3
