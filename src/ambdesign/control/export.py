"""Controller export: a JSON document and a C header of second-order sections.

Text generation only; the CLI writes through :mod:`ambdesign.io`.

JSON (``controller_export``)::

    {"plant": {"A", "B", "C", "D"},            # design plant: coil current [A] -> position [m]
     "continuous": {"A", "B", "C", "D"},       # K: position [m] -> K y; coil current u = -K y [A]
     "discrete": {"A", "B", "C", "D", "dt", "method"},
     "bandwidth_hz", "recovery", ...}

C header (``c_header``): the controller as the DSP runs it
(:mod:`ambdesign.control.dsp`): a state struct, ``_init``/``_reset``, a
``static inline`` step returning the coil-current command ``u = -K y`` clipped
at the amplifier's current limit, with conditional-integration anti-windup on
the integrator mode; ``float`` or ``double``; no dynamic memory. The
second-order sections (:func:`second_order_sections`) remain for display and
checks.

References
----------
Oppenheim and Schafer, *Discrete-Time Signal Processing*, 3rd ed., sec. 6.3
(cascade form). Astrom and Hagglund (2006), *Advanced PID Control*, sec. 3.5
(anti-windup).
"""

from __future__ import annotations

import math
import re
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.dsp import dsp_form
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace

FORMAT_VERSION = 1


def _matrices(system: StateSpace) -> dict[str, Any]:
    return {"A": system.A.tolist(), "B": system.B.tolist(), "C": system.C.tolist(), "D": system.D.tolist()}


def controller_export(design: Any, *, current_limit: float | None = None,
                      delay: int = 1) -> dict[str, Any]:
    """The JSON export document of a controller (LQG/LTR or given).

    Parameters
    ----------
    design : LtrDesign or GivenDesign
    current_limit : float, optional
        Output saturation [A]; adds the DSP form (:mod:`ambdesign.control.dsp`) when given.
    delay : int
        Computation delay the analysis assumed [samples].

    Returns
    -------
    dict
        JSON-ready (SI units; frequencies in Hz where the key says ``_hz``).
    """
    d = design.discrete
    doc: dict[str, Any] = {
        "format": "ambdesign-controller",
        "format_version": FORMAT_VERSION,
        "sign_convention": "u = -K y: input rotor position [m], output coil current [A]",
        "type": "ltr" if hasattr(design, "recovery_automatic") else design.form,
        "plant": _matrices(design.plant),
        "continuous": _matrices(design.controller),
        "discrete": {**_matrices(d), "dt": d.dt, "method": design.discretisation},
        "bandwidth_hz": design.bandwidth,
        "recovery": getattr(design, "recovery", None),
        "sample_rate_hz": design.sample_rate,
        "prewarp_frequency_hz": design.prewarp_frequency,
        "crossover_hz": design.crossover,
        "delay_samples": delay,
    }
    if current_limit is not None:
        f = dsp_form(d, current_limit=current_limit, delay=delay)
        doc["dsp"] = {
            "A": f.A.tolist(), "B": f.B.tolist(), "C": f.C.tolist(), "D": f.D,
            "b_i": f.b_i, "c_i": f.c_i, "has_integrator": f.has_integrator,
            "current_limit": f.current_limit,
            "anti_windup": "conditional integration (ambdesign.control.dsp)",
        }
    return doc


def zeros_poles_gain(system: StateSpace) -> tuple[NDArray[Any], NDArray[Any], float]:
    """Zeros, poles and gain of a SISO (discrete or continuous) state space.

    Poles are the eigenvalues of ``A``; zeros the finite generalised
    eigenvalues of the Rosenbrock pencil ``([[A, B], [C, D]], diag(I, 0))``
    (Emami-Naeini and Van Dooren 1982), which avoids forming polynomials.
    The gain ``k`` of ``k prod(z - z_i) / prod(z - p_i)`` is matched to the
    state-space response at one point away from poles and zeros.
    """
    import scipy.linalg as sl

    n = system.order
    M = np.block([[system.A, system.B], [system.C, system.D]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    w = sl.eigvals(M, N)
    zeros = w[np.isfinite(w) & (np.abs(w) < 1e12)]
    poles = np.linalg.eigvals(system.A)
    # evaluate on the unit circle (discrete) or imaginary axis (continuous) away from roots
    point = np.exp(0.7j) if system.dt > 0 else 1j * (1.0 + float(np.max(np.abs(poles), initial=1.0)))
    h = system.evaluate(np.array([point]))[0]
    ratio = np.prod(point - zeros) / np.prod(point - poles)
    return zeros, poles, float(np.real(h / ratio))


def second_order_sections(system: StateSpace) -> NDArray[Any]:
    """Cascade of biquads of a discrete SISO system.

    Returns
    -------
    ndarray, shape (k, 6)
        Rows ``[b0, b1, b2, 1, a1, a2]`` (scipy's ``sos`` layout), gain
        folded into the first section; poles paired nearest the unit circle
        last (``scipy.signal.zpk2sos``).
    """
    from scipy.signal import zpk2sos

    z, p, k = zeros_poles_gain(system)
    sos: NDArray[Any] = zpk2sos(z, p, k, pairing="nearest")
    return sos


def _identifier(name: str) -> str:
    ident = re.sub(r"[^0-9a-zA-Z_]", "_", name).strip("_").lower() or "ambdesign_axial"
    return ident if not ident[0].isdigit() else f"c_{ident}"


Precision = Literal["double", "float"]


def c_header(design: Any, *, name: str = "ambdesign_axial", source: str = "",
             current_limit: float, delay: int = 1, precision: Precision = "double") -> str:
    """C99 header of the controller as it runs on the DSP (:mod:`ambdesign.control.dsp`).

    A state struct, ``_init``/``_reset``, and ``_step`` computing one sample: the
    state-space update, the coil-current command ``u = -K y`` clipped at the
    amplifier's ``current_limit``, and conditional-integration anti-windup on the
    integrator mode. No dynamic memory, no libm.

    Parameters
    ----------
    design : LtrDesign or GivenDesign
        Its ``discrete`` controller is exported.
    name : str
        Prefix of the C identifiers.
    source : str
        Where the design came from (a comment line).
    current_limit : float
        Output saturation [A].
    delay : int
        Computation delay the analysis assumed [samples] (documented, not applied:
        the DSP writes the command at its next interrupt).
    precision : {"double", "float"}
        Arithmetic type of the coefficients and state.

    Returns
    -------
    str
    """
    if precision not in ("double", "float"):
        raise DesignError(f"expected precision 'double' or 'float', instead received {precision!r}")
    form = dsp_form(design.discrete, current_limit=current_limit, delay=delay)
    ident = _identifier(name)
    up = ident.upper()
    guard = f"{up}_H"
    real = f"{ident}_real"
    suffix = "f" if precision == "float" else ""

    def lit(v: float) -> str:
        text = f"{v:.9g}" if precision == "float" else f"{v:.17g}"
        if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
            text += ".0"
        return text + suffix

    m = form.order
    fs = 1.0 / form.dt
    bw = getattr(design, "bandwidth", None)
    what = (f"LQG/LTR controller, designated bandwidth {bw:g} Hz" if bw
            else f"given controller ({getattr(design, 'form', '?')})")
    lines = [
        f"/* {ident}.h - axial {what}, generated by ambdesign. Do not edit. */",
        *([f"/* design: {source} */"] if source else []),
        f"/* {design.discretisation} at {fs:g} Hz, {precision}; continuous crossover "
        f"{design.crossover:.4g} Hz, phase margin {math.degrees(design.phase_margin):.1f} deg. */",
        "/* Call <name>_step once per sample with the position error y [m] (measured minus",
        "   reference); it returns the coil-current command [A], u = -K y clipped at",
        f"   +-{current_limit:g} A. The analysis assumed the command is written {delay} sample(s)",
        "   later (controller.delay). Algorithm (ambdesign.control.dsp):",
        "     x[k+1]  = A x[k] + B y[k]          (regular part)",
        "     xi[k+1] = xi[k] + b_i y[k]         (integrator mode)",
        "     i[k]    = clip(-(C x[k] + c_i xi[k] + D y[k]))",
        "   Anti-windup by conditional integration: while the command is clipped, xi is not",
        "   updated when that would drive the command further beyond the limit.",
        "   C99, no dynamic memory, no library calls. */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "",
        f"typedef {precision} {real};",
        "",
        f"#define {up}_SAMPLE_RATE_HZ {fs:.17g}",
        f"#define {up}_ORDER {m}",
        f"#define {up}_HAS_INTEGRATOR {1 if form.has_integrator else 0}",
        f"#define {up}_CURRENT_LIMIT_A {lit(current_limit)}",
        f"#define {up}_DELAY_SAMPLES {delay}",
        "",
        "typedef struct {",
        f"    {real} x[{max(m, 1)}];  /* regular states */",
        f"    {real} xi;  /* integrator mode */",
        f"}} {ident}_state;",
        "",
    ]
    if m:
        rows = ",\n".join("    {" + ", ".join(lit(v) for v in row) + "}" for row in form.A)
        lines += [
            f"static const {real} {ident}_A[{m}][{m}] = {{",
            rows,
            "};",
            f"static const {real} {ident}_B[{m}] = {{" + ", ".join(lit(v) for v in form.B[:, 0]) + "};",
            f"static const {real} {ident}_C[{m}] = {{" + ", ".join(lit(v) for v in form.C[0]) + "};",
        ]
    lines += [f"static const {real} {ident}_D = {lit(form.D)};"]
    if form.has_integrator:
        lines += [
            f"static const {real} {ident}_B_I = {lit(form.b_i)};",
            f"static const {real} {ident}_C_I = {lit(form.c_i)};",
        ]
    lines += [
        "",
        "/* Zero state: before the first sample and after a fault. */",
        f"static inline void {ident}_reset({ident}_state *s)",
        "{",
        "    int i;",
        f"    for (i = 0; i < {max(m, 1)}; ++i) {{",
        f"        s->x[i] = ({real})0;",
        "    }",
        f"    s->xi = ({real})0;",
        "}",
        "",
        f"static inline void {ident}_init({ident}_state *s)",
        "{",
        f"    {ident}_reset(s);",
        "}",
        "",
        "/* One sample: position error y [m] in, clipped coil-current command [A] out. */",
        f"static inline {real} {ident}_step({ident}_state *s, {real} y)",
        "{",
        f"    {real} u = {ident}_D * y;",
        f"    {real} cmd, out;",
    ]
    if m:
        lines += [
            f"    {real} next[{m}];",
            "    int i, j;",
            f"    for (i = 0; i < {m}; ++i) {{",
            f"        u += {ident}_C[i] * s->x[i];",
            "    }",
        ]
    if form.has_integrator:
        lines += [f"    u += {ident}_C_I * s->xi;"]
    lines += [
        "    cmd = -u;",
        f"    out = cmd > {up}_CURRENT_LIMIT_A ? {up}_CURRENT_LIMIT_A "
        f": (cmd < -{up}_CURRENT_LIMIT_A ? -{up}_CURRENT_LIMIT_A : cmd);",
    ]
    if m:
        lines += [
            f"    for (i = 0; i < {m}; ++i) {{",
            f"        next[i] = {ident}_B[i] * y;",
            f"        for (j = 0; j < {m}; ++j) {{",
            f"            next[i] += {ident}_A[i][j] * s->x[j];",
            "        }",
            "    }",
            f"    for (i = 0; i < {m}; ++i) {{",
            "        s->x[i] = next[i];",
            "    }",
        ]
    if form.has_integrator:
        lines += [
            "    {",
            f"        const {real} step = {ident}_B_I * y;",
            f"        if (out == cmd || (-{ident}_C_I * step) * cmd < ({real})0) {{",
            "            s->xi += step;",
            "        }",
            "    }",
        ]
    lines += [
        "    return out;",
        "}",
        "",
        f"#endif /* {guard} */",
    ]
    return "\n".join(lines) + "\n"


def sos_response(sos: NDArray[Any], frequency: NDArray[Any], dt: float) -> NDArray[Any]:
    """Frequency response of a biquad cascade at ``frequency`` [Hz] (for checks and plots)."""
    z = np.exp(2j * np.pi * np.asarray(frequency, float) * dt)
    out = np.ones(z.shape, dtype=complex)
    for b0, b1, b2, a0, a1, a2 in sos:
        out *= (b0 + b1 / z + b2 / z**2) / (a0 + a1 / z + a2 / z**2)
    return out
