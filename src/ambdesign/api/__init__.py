"""The public Python API: load a spec, check it, get the plant and controller as python-control objects.

A consumer of the calculators, like the CLI (it may import every package
before ``cli``); ``ambdesign/__init__.py`` re-exports it lazily so that
``import ambdesign`` and ``ambdesign --help`` stay light. python-control is
imported only inside ``to_control``.

Examples
--------
>>> import ambdesign
>>> design = ambdesign.load(ambdesign.bundled_spec())
>>> ambdesign.check(design).passed
True
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ambdesign.analyses import Results
    from ambdesign.gates.verdict import CheckOutcome
    from ambdesign.lti import StateSpace
    from ambdesign.model import Design

__all__ = ["Controller", "Plant", "bundled_spec", "check", "controller", "load", "plant", "results"]


def bundled_spec() -> Path:
    """Path of the bundled fan spec (Yeh 2015), the default of every CLI command."""
    from ambdesign.spec import bundled_spec_path

    return bundled_spec_path()


def load(path: str | Path) -> Design:
    """Load and validate a spec file.

    Parameters
    ----------
    path : str or Path
        The YAML spec; data files it names are resolved against its folder.

    Returns
    -------
    Design
        The frozen SI design model.

    Raises
    ------
    ambdesign.errors.SpecError
        Every problem found, each located (``fan.yaml:14:9 rotor.mass: expected ...``)
        in ``.problems``.
    """
    from ambdesign.spec import load_spec

    return load_spec(path)


# One lazy results mapping per design object, so check(), plant() and controller()
# of the same design share the analyses (a Design holds dicts, so it is not hashable:
# keyed by id, dropped when the design is garbage-collected).
_RESULTS: dict[int, Results] = {}


def results(design: Design) -> Results:
    """The calculators' result objects of ``design``, computed on first access.

    ``results(design)["campbell"]`` is the Campbell diagram
    (:class:`ambdesign.rotor.campbell.CampbellResult`), ``["controller"]`` the
    LQG/LTR design, ``["budget"]`` the axial budget, ...; the names are those of
    :data:`ambdesign.analyses.ANALYSES`. Each result is a frozen dataclass with
    SI fields and ``to_dict()``.
    """
    from ambdesign.analyses import Results

    key = id(design)
    found = _RESULTS.get(key)
    if found is not None and found.design is design:
        return found
    made = Results(design)
    _RESULTS[key] = made
    weakref.finalize(design, _RESULTS.pop, key, None)
    return made


def check(design: Design, *, label: str | None = None) -> CheckOutcome:
    """The verdict of ``ambdesign check`` on ``design``, as data.

    Returns
    -------
    CheckOutcome
        ``.passed`` (no error gate fails), ``.summary`` (the verdict line),
        ``.root_causes``, ``.gates`` (each with ``id``, ``status`` (pass /
        fail / warn / not-run: the word the CLI prints), ``passed``,
        ``value`` (None where the quantity does not exist: ``missing``,
        ``because``), ``limit``, ``unit``, ``margin``, ``difference``,
        ``severity``, ``explanation``), ``.warnings`` and ``.to_dict()``
        (the JSON of ``check --json``).
    """
    from ambdesign.gates.verdict import run_check

    return run_check(design, spec_label=label or design.name, results=results(design))


def _to_control(ss: StateSpace, *, name: str, inputs: str, outputs: str) -> Any:
    import control

    return control.ss(ss.A, ss.B, ss.C, ss.D, ss.dt, name=name, inputs=inputs, outputs=outputs)


@dataclass(frozen=True)
class Plant:
    """The axial design plant: coil current [A] in, rotor position (up) [m] out.

    Attributes
    ----------
    state_space : ambdesign.lti.StateSpace
        The numpy-only realisation the controller was designed on.
    result : PlantResult
        The whole plant analysis (physics and identified models, their comparison).
    """

    state_space: StateSpace
    result: Any

    def to_control(self) -> Any:
        """The plant as a continuous ``control.StateSpace`` (input ``i`` [A], output ``z`` [m])."""
        return _to_control(self.state_space, name="plant", inputs="i", outputs="z")


def plant(design: Design) -> Plant:
    """The design plant of ``design`` (``results(design)["plant"].nominal``)."""
    res = results(design)["plant"]
    return Plant(state_space=res.nominal, result=res)


@dataclass(frozen=True)
class Controller:
    """The axial controller, for negative feedback: ``u = -K y``.

    Input: rotor position ``z`` [m]; output: coil current ``i`` [A]. Closing the
    loop is ``control.feedback(plant, K)`` (python-control's default sign, -1).

    Attributes
    ----------
    continuous : ambdesign.lti.StateSpace
        K(s).
    discrete : ambdesign.lti.StateSpace or None
        K(z) at the spec's sample rate (``dt`` = 1 / sample rate) when the design has one.
    result : Any
        The analysis result it comes from (``results(design)["controller"]``).
    """

    continuous: StateSpace
    discrete: StateSpace | None
    result: Any

    #: the feedback sign: the current is ``-K`` times the position.
    sign: int = -1

    @property
    def dt(self) -> float | None:
        """Sample time of the discrete controller [s] (None when there is none)."""
        return None if self.discrete is None else self.discrete.dt

    def to_control(self, *, discrete: bool = False) -> Any:
        """``control.StateSpace`` of K (continuous, or discrete with ``dt`` when ``discrete``)."""
        if discrete:
            if self.discrete is None:
                from ambdesign.errors import DesignError

                raise DesignError("expected a discrete controller in the design, instead received none")
            return _to_control(self.discrete, name="controller", inputs="z", outputs="i")
        return _to_control(self.continuous, name="controller", inputs="z", outputs="i")


def controller(design: Design) -> Controller:
    """The controller of ``design`` (``results(design)["controller"]``), for ``u = -K y``."""
    res = results(design)["controller"]
    return Controller(
        continuous=res.controller, discrete=getattr(res, "discrete", None), result=res
    )
