"""Every bound on input size in one place: the spec, study (and design-problem) files and their lists.

Specs and studies come from strangers (CI runs ``check`` on pull requests), so
every list and every count that sets work or memory has a maximum here, and
the product that sets memory (speeds x harmonics, frequencies, variants per
chunk) is held to a budget stated in MB (:func:`check_memory`). The schema
classes take their ``max_length``/``le`` from these names, docs/security.md
prints them, and a file that goes past one gets a located exit-2 error that
names the limit and the flag or field that raises it.

Imports nothing of ambdesign but the error family (ground floor).
"""

from __future__ import annotations

import unicodedata

from ambdesign.errors import MAX_PROBLEMS as _MAX_PROBLEMS

# --- files -------------------------------------------------------------------------------------

#: largest spec or study file read [bytes]
MAX_FILE_BYTES = 1_000_000
#: largest number of YAML nodes: keys, values, alias re-visits and merged keys all count
MAX_NODES = 100_000
#: longest mapping key [characters] (spec keys are field names, gate ids and dotted paths)
MAX_KEY_CHARS = 100
#: problems one error reports, one line each (the rest are counted in one more line)
MAX_PROBLEMS = _MAX_PROBLEMS

# --- lists and counts of a spec ------------------------------------------------------------------

#: passive bearings of a spec
MAX_PASSIVE_BEARINGS = 20
#: rings listed one by one on either side of a passive bearing (``rotor_rings``, ``stator_rings``)
MAX_RINGS = 50
#: rings of one stack (``rotor_stack.count``, ``stator_stack.count``)
MAX_STACK_COUNT = 50
#: excitation orders of ``analysis.harmonics``
MAX_HARMONICS = 20
#: ``analysis.speed_points`` (Campbell diagram, unbalance response)
MAX_SPEED_POINTS = 100_000
#: ``analysis.frequency_points`` (loop analyses)
MAX_FREQUENCY_POINTS = 100_000
#: ``analysis.disturbance_speeds``
MAX_DISTURBANCE_SPEEDS = 20
#: ``plant.structural_modes``
MAX_STRUCTURAL_MODES = 20
#: coefficients of a given polynomial, or factors of a factored one (``num``, ``den``)
MAX_COEFFICIENTS = 50
#: rows (and columns) of a given state-space matrix (``controller.A`` ...)
MAX_STATES = 50
#: entries of ``gates`` (there are fewer gates; an unknown id is an error anyway)
MAX_GATE_ENTRIES = 100
#: characters of a free text (a gate's ``reason``)
MAX_TEXT_CHARS = 2_000

# --- command-line grids -------------------------------------------------------------------------

#: bandwidths of ``sweep`` (``(--to - --from) / --step``)
MAX_SWEEP_POINTS = 10_000
#: tilting stiffnesses overlaid by ``campbell --tilt-stiffness``
MAX_OVERLAYS = 20

# --- studies -------------------------------------------------------------------------------------

#: Monte Carlo samples (or grid points) a study may ask for without ``--max-samples`` (a few
#: CPU-minutes for the bundled fan; 10,000,000 took about 6 CPU-hours)
MAX_SAMPLES = 100_000
#: largest value ``--max-samples`` accepts (the count a study can ever reach)
MAX_SAMPLES_CEILING = 10_000_000
#: variants per evaluated chunk
MAX_CHUNK_SIZE = 10_000
#: toleranced parameters of a Monte Carlo study
MAX_PARAMETERS = 100
#: explored parameters of a grid
MAX_GRID_PARAMETERS = 10
#: levels of one grid parameter
MAX_GRID_LEVELS = 10_000
#: grid points (the product of every parameter's levels); counts against --max-samples too
MAX_GRID_POINTS = MAX_SAMPLES
#: fixed edits of a study (``overrides``)
MAX_OVERRIDES = 100
#: gate ids a study names
MAX_STUDY_GATES = 100

# --- design problems (optimisation) ------------------------------------------------------------

#: candidates per generation of a design search
MAX_POPULATION = 1_000
#: generations of a design search
MAX_GENERATIONS = 1_000

# --- memory ------------------------------------------------------------------------------------

#: memory the analyses of one evaluation (a design, or one chunk of a study) may plan for [MB]
#: by default; ``ambdesign --max-memory MB`` raises (or lowers) it for one run
MEMORY_BUDGET_MB = 2_000
#: the budget in force (:func:`set_memory_budget`; the CLI sets it on every run)
_budget_mb: float = MEMORY_BUDGET_MB
#: bytes one (variant, speed point) costs: the Campbell eigen-solve and the unbalance response keep
#: complex 4 x 4 state matrices, their eigenvectors and the responses of every speed (measured: the
#: bundled fan at 100,000 speed points: 2,220 bytes on main after issues 21-25, up from under 1,000;
#: 16 clearance planes instead of the fan's 2 add about 140; docs/security.md)
BYTES_PER_SPEED = 2_500
#: bytes one (variant, speed point, harmonic) adds (an unbalance response per order; measured 224)
BYTES_PER_SPEED_HARMONIC = 250
#: bytes one (variant, frequency point) costs: loop responses, sensitivities, the small-gain test
BYTES_PER_FREQUENCY = 2_500


def set_memory_budget(mb: float | None) -> None:
    """Set the memory budget of this process [MB] (None: back to :data:`MEMORY_BUDGET_MB`)."""
    global _budget_mb
    _budget_mb = MEMORY_BUDGET_MB if mb is None else float(mb)


def memory_budget() -> float:
    """The memory budget in force [MB]."""
    return _budget_mb


def analysis_mb(*, speed_points: int, harmonics: int, frequency_points: int, variants: int = 1) -> float:
    """Memory the analyses plan for [MB]: ``variants x (speeds x (a + b harmonics) + frequencies x c)``.

    The coefficients (:data:`BYTES_PER_SPEED`, :data:`BYTES_PER_SPEED_HARMONIC`,
    :data:`BYTES_PER_FREQUENCY`) are the measured peak resident memory per point
    above the interpreter's, rounded up (tests/test_limits.py holds the worst accepted
    spec and study chunk under the budget with ``resource`` limits).
    """
    per_variant = (
        speed_points * (BYTES_PER_SPEED + BYTES_PER_SPEED_HARMONIC * harmonics)
        + frequency_points * BYTES_PER_FREQUENCY
    )
    return variants * per_variant / 1e6


def check_memory(
    *,
    speed_points: int,
    harmonics: int,
    frequency_points: int,
    variants: int = 1,
    budget_mb: float | None = None,
    fields: tuple[str, ...] = ("analysis.speed_points", "analysis.harmonics", "analysis.frequency_points"),
) -> None:
    """Refuse an evaluation whose planned memory exceeds the budget (a :class:`LimitError`, exit 2).

    Parameters
    ----------
    speed_points, harmonics, frequency_points : int
        The spec's grids.
    variants : int
        Designs evaluated together (a study's ``chunk_size``).
    budget_mb : float, optional
        The budget [MB] (default :func:`memory_budget`, set by ``--max-memory``).
    fields : tuple of str
        The fields the error points at (the first one locates it).
    """
    from ambdesign.errors import LimitError

    budget = _budget_mb if budget_mb is None else budget_mb
    need = analysis_mb(
        speed_points=speed_points, harmonics=harmonics, frequency_points=frequency_points, variants=variants
    )
    if need > budget:
        what = f"{variants:,} variants x " if variants > 1 else ""
        raise LimitError(
            f"expected analyses within the memory budget of {budget:,.0f} MB, instead received "
            f"{what}{speed_points:,} speed points x {harmonics:,} harmonic(s) and {frequency_points:,} "
            f"frequency points, about {need:,.0f} MB (fewer points"
            + (" or a smaller chunk_size" if variants > 1 else "")
            + ", or raise the budget with ambdesign --max-memory MB)",
            fields=fields,
        )


# --- text ----------------------------------------------------------------------------------------

#: format characters that reorder or hide text on a terminal (bidirectional overrides, isolates)
_BIDI = frozenset("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f")


def unsafe_character(text: str) -> str | None:
    """The first character of ``text`` no terminal, XML file or report should receive, or None.

    Control characters (C0 but tab and line feed, DEL, C1: ``ESC`` starts a terminal escape
    sequence), lone surrogates and the bidirectional overrides. Carriage return is refused too:
    it rewrites the line it appears in.
    """
    for ch in text:
        if ch in "\t\n":
            continue
        cat = unicodedata.category(ch)
        if cat in ("Cc", "Cs") or ch in _BIDI:
            return ch
    return None
