"""The verdict of ``check`` as data: JSON document and JUnit XML.

Consumers of the gate list; no printing here (the CLI prints).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any
from xml.etree import ElementTree as ET

from ambdesign import __version__
from ambdesign.gates import Gate


@dataclass(frozen=True)
class CheckOutcome:
    """The verdict on one spec.

    Attributes
    ----------
    spec : str
        The spec as named by the user.
    name : str
        The design's name.
    gates : tuple of Gate
    results : dict
        Analysis name -> JSON-ready dict (SI).
    warnings : tuple of str
        Problems with the spec's gate settings that do not change the verdict
        (a gate relaxed in the spec that did not run).
    policy : str or None
        The CI policy file the gates were judged under (``check --policy``).
    """

    spec: str
    name: str
    gates: tuple[Gate, ...]
    results: dict[str, Any]
    warnings: tuple[str, ...] = ()
    policy: str | None = None

    @property
    def passed(self) -> bool:
        """True when no error-severity gate fails."""
        return not any(g.blocking for g in self.gates)

    @property
    def root_causes(self) -> tuple[str, ...]:
        """The gates that explain a failure: each failing error gate, or the gate it fails because of.

        A gate failing ``because static-stability`` is not a cause of its
        own; the unstable rotor is (even when that gate is relaxed to a
        warning, it is what the failing error gates wait for).
        """
        out: dict[str, None] = {}
        for g in self.gates:
            if g.blocking:
                out.setdefault(g.because or g.id, None)
        return tuple(out)

    @property
    def summary(self) -> str:
        """The verdict in one line (``FAIL: 5 error gates, 7 warnings; cause static-stability, ...``).

        ``PASS: 26 gates, 7 warnings`` when no error gate fails. At most
        three root causes are named (``and 6 more``): the line stays one
        line of a CI log.
        """
        n_err = sum(1 for g in self.gates if g.blocking)
        n_warn = sum(1 for g in self.gates if g.ran and not g.passed and g.severity == "warning")
        n_skip = sum(1 for g in self.gates if not g.ran)
        notes = [f"{n_warn} warning{'s' if n_warn != 1 else ''}"] if n_warn else []
        notes += [f"{n_skip} not run"] if n_skip else []
        tail = "".join(f", {n}" for n in notes)
        if self.passed:
            return f"PASS: {len(self.gates)} gates{tail}"
        causes = self.root_causes
        named = ", ".join(causes[:3]) + (f" and {len(causes) - 3} more" if len(causes) > 3 else "")
        return f"FAIL: {n_err} error gate{'s' if n_err != 1 else ''}{tail}; cause {named}"

    @property
    def model(self) -> dict[str, str]:
        """The rotor model the rotor gates ran on: ``{"rotor": "free" | "fixed-point", "note": ...}``."""
        s = self.results.get("static_stability") or {}
        return {"rotor": s.get("model", ""), "note": s.get("note", "")}

    def to_dict(self) -> dict[str, Any]:
        """The documented JSON document (docs/json.md)."""
        return {
            "ambdesign": __version__,
            "spec": self.spec,
            "name": self.name,
            "passed": self.passed,
            "verdict": self.summary,
            "root_causes": list(self.root_causes),
            "model": self.model,
            "gates": [g.to_dict() for g in self.gates],
            "warnings": list(self.warnings),
            "policy": self.policy,
            "results": self.results,
        }


@dataclass(frozen=True)
class CheckError:
    """A spec that could not be checked (invalid input, unreadable file...).

    In the JSON it is an entry with ``passed: false`` and ``error`` (exit code and
    messages); in JUnit a testsuite with one ``<error>`` testcase, so a CI viewer shows
    it red.

    Attributes
    ----------
    spec : str
        The spec as named by the user.
    exit_code : int
        The exit code of the error (2 invalid input).
    messages : tuple of str
        One located line per problem.
    """

    spec: str
    exit_code: int
    messages: tuple[str, ...]

    passed = False

    def to_dict(self) -> dict[str, Any]:
        """The JSON entry of an invalid spec (docs/json.md)."""
        return {
            "ambdesign": __version__,
            "spec": self.spec,
            "name": None,
            "passed": False,
            "error": {"exit_code": self.exit_code, "messages": list(self.messages)},
            "gates": [],
            "results": {},
        }


def run_check(
    design: Any, *, spec_label: str, only: set[str] | None = None, results: Any = None, policy: Any = None
) -> CheckOutcome:
    """Evaluate every enabled gate of a design and collect the analyses they used.

    ``results`` (an :class:`~ambdesign.analyses.Results` of ``design``) lets a
    caller that needs the analyses too (the report) share them; by default a
    fresh one is made. The verdict records the analyses computed by then. ``policy`` (a CI
    job's :class:`~ambdesign.gates.policy.Policy`) is enforced on the design first (a fresh
    ``results`` then), and every relaxation it refuses fails the verdict.
    """
    from ambdesign.analyses import Results
    from ambdesign.gates import definitions, evaluate, relaxed

    refused: dict[str, tuple[str, ...]] = {}
    if policy is not None:
        from ambdesign.gates.policy import enforce

        design, refused = enforce(design, policy)  # before any analysis: a limit can shape one
        results = None
    if results is None:
        results = Results(design)
    results["bounds"]  # always reported, even with every gate disabled
    results["static_stability"]  # names the rotor model (and its assumption) in every verdict
    gates = evaluate(design, results, only=only, policy=policy, refused=refused)
    defs = definitions()
    warnings = tuple(
        f"gates.{g.id} relaxes a gate that did not run ({g.not_run}); the relaxation has no effect"
        for g in gates
        if g.not_run is not None
        and not g.not_run.startswith("disabled in the spec")
        and relaxed(design.gates.get(g.id), defs[g.id])
    )
    return CheckOutcome(
        spec=spec_label,
        name=design.name,
        gates=tuple(gates),
        results={k: v.to_dict() for k, v in results.computed().items()},
        warnings=warnings,
        policy=policy.file if policy is not None else None,
    )


def junit_message(g: Gate) -> str:
    """One line on an evaluated gate for JUnit: value, limit and margin, in SI; no non-finite number.

    ``value -`` (and no margin) for a quantity that does not exist, with the
    gate it fails because of; the margin relative when that means something,
    else the difference in the gate's unit.
    """
    from ambdesign.display import finite

    sense = ">=" if g.sense == "min" else "<="
    limit = "none" if g.limit is None else f"{finite(g.limit):.6g} {g.unit}"
    if g.value is None:
        why = f" because {g.because} fails" if g.because else f" ({g.missing})" if g.missing else ""
        return f"{g.title}: value -{why}, limit {limit} ({sense})"
    if g.margin is not None:
        margin = f"{finite(g.margin):+.2%}"
    else:
        margin = f"{finite(g.difference if g.difference is not None else 0.0):+.6g} {g.unit}"
    return f"{g.title}: value {finite(g.value):.6g} {g.unit}, limit {limit} ({sense}), margin {margin}"


def junit_xml(outcomes: Sequence[CheckOutcome | CheckError]) -> str:
    """JUnit XML: one testsuite per spec, one testcase per gate.

    A failing error gate is a ``<failure>`` carrying the explanation; a failing
    warning gate is ``<skipped>`` with the explanation and the spec's reason; a
    spec that could not be checked is one testcase ``spec`` with an ``<error>``
    carrying its messages; a gate that did not run is ``<skipped>`` with why it
    did not.
    """
    root = ET.Element("testsuites", name="ambdesign")
    total = failures = skipped = errors = 0
    for o in outcomes:
        suite = ET.SubElement(root, "testsuite", name=f"ambdesign: {o.spec}")
        if isinstance(o, CheckError):
            case = ET.SubElement(suite, "testcase", classname=f"ambdesign.{o.spec}", name="spec")
            first = o.messages[0] if o.messages else "invalid input"
            e = ET.SubElement(case, "error", message=first, type="InvalidInput")
            e.text = "\n".join(o.messages)
            for key, val in (("tests", "1"), ("failures", "0"), ("errors", "1"), ("skipped", "0")):
                suite.set(key, val)
            total += 1
            errors += 1
            continue
        nf = ns = 0
        for g in o.gates:
            case = ET.SubElement(suite, "testcase", classname=f"ambdesign.{o.spec}", name=g.id)
            _relaxation_properties(case, g)
            if g.violation is not None:
                f = ET.SubElement(case, "failure", message=g.violation, type="PolicyViolation")
                f.text = f"{g.title}: {g.violation}. Relaxed: {g.reason or 'no reason given'}"
                nf += 1
                continue
            if not g.ran:
                s = ET.SubElement(case, "skipped", message=f"not run: {g.not_run}")
                s.text = f"{g.title}: not run: {g.not_run}." + (
                    f" Relaxed: {g.reason}" if g.reason else ""
                )
                ns += 1
                continue
            msg = junit_message(g)
            if not g.passed and g.severity == "error":
                f = ET.SubElement(case, "failure", message=msg, type="GateFailed")
                f.text = g.explanation
                nf += 1
            elif not g.passed:
                s = ET.SubElement(case, "skipped", message=f"warning: {msg}")
                s.text = g.explanation + (f" Relaxed: {g.reason}" if g.reason else "")
                ns += 1
            else:
                out = ET.SubElement(case, "system-out")
                out.text = f"{msg}. {g.explanation}"
        suite.set("tests", str(len(o.gates)))
        suite.set("failures", str(nf))
        suite.set("errors", "0")
        suite.set("skipped", str(ns))
        total += len(o.gates)
        failures += nf
        skipped += ns
    root.set("tests", str(total))
    root.set("failures", str(failures))
    root.set("errors", str(errors))
    root.set("skipped", str(skipped))
    ET.indent(root)
    text = '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
    return xml_safe(text)


def _relaxation_properties(case: ET.Element, g: Gate) -> None:
    """A relaxed gate's testcase carries what was relaxed and why (a reviewer sees it in CI)."""
    if g.relaxation is None:
        return
    props = ET.SubElement(case, "properties")
    ET.SubElement(props, "property", name="relaxation", value=g.relaxation)
    ET.SubElement(props, "property", name="reason", value=g.reason or "")


#: characters XML 1.0 cannot hold at all, even escaped (C0 controls but tab, LF, CR; U+FFFE, U+FFFF;
#: lone surrogates)
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff\ud800-\udfff]")


def xml_safe(text: str) -> str:
    """``text`` with every character XML 1.0 forbids written as a visible ``\\xNN`` escape.

    ElementTree escapes ``<``, ``&`` and quotes but writes control characters as they are, which
    makes the whole file invalid (a CI viewer then shows no result for any spec of the run). The
    markup ElementTree writes never holds such a character, so replacing them in the final text
    only touches content.
    """
    return _NOT_XML.sub(lambda m: f"\\x{ord(m.group()):02x}" if ord(m.group()) < 0x100 else
                        f"\\u{ord(m.group()):04x}", text)
