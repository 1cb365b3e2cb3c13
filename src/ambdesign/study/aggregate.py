"""A study's statistics: yields with confidence intervals, worst samples, sensitivities.

- Yield of a gate: the fraction of samples it passes, over the samples it
  applies to; the overall yield: the fraction passing every error-severity
  gate. Intervals: Wilson score (default) or Clopper-Pearson, from
  ``scipy.stats.binomtest(...).proportion_ci``.
- Sensitivity: Spearman's rank correlation (``scipy.stats.spearmanr``)
  between each parameter and each sample's worst error-gate margin (and each
  gate's margin), ranked by its magnitude: which parameters drive the
  failures, monotone relations included, without assuming linearity.
- Worst samples: the lowest worst margins, with their values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.study.evaluate import ChunkResult
from ambdesign.study.schema import Study

FloatArray = NDArray[np.float64]
Method = Literal["wilson", "exact"]


@dataclass(frozen=True)
class Yield:
    """A pass fraction and its confidence interval.

    Attributes
    ----------
    value : float
        passed / count (NaN when count is 0).
    low, high : float
        Confidence interval of the fraction.
    passed, count : int
    """

    value: float
    low: float
    high: float
    passed: int
    count: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "value": self.value,
            "low": self.low,
            "high": self.high,
            "passed": self.passed,
            "count": self.count,
        }


def proportion(passed: int, count: int, *, confidence: float, method: Method = "wilson") -> Yield:
    """Pass fraction with its confidence interval (Wilson score or Clopper-Pearson exact).

    References
    ----------
    E. B. Wilson, J. Am. Stat. Assoc. 22 (1927) 209; C. J. Clopper and E. S.
    Pearson, Biometrika 26 (1934) 404; via ``scipy.stats.binomtest``.
    """
    if count == 0:
        return Yield(math.nan, math.nan, math.nan, 0, 0)
    from scipy.stats import binomtest

    ci = binomtest(passed, count).proportion_ci(confidence_level=confidence, method=method)
    return Yield(passed / count, float(ci.low), float(ci.high), passed, count)


@dataclass(frozen=True)
class StudyResult:
    """Every sample of a study and its statistics.

    Attributes
    ----------
    study : Study
    index : ndarray, shape (n,)
        Sample numbers.
    values : ndarray, shape (n, p)
        Parameter values [SI].
    value, limit, margin, passed : ndarray, shape (n, g)
        Per gate (see :class:`~ambdesign.study.evaluate.ChunkResult`).
    errors : tuple of str
        Per sample.
    method : {"wilson", "exact"}
        Confidence interval method.
    """

    study: Study
    index: NDArray[np.int64]
    values: FloatArray
    value: FloatArray
    limit: FloatArray
    margin: FloatArray
    passed: FloatArray
    errors: tuple[str, ...]
    method: Method = "wilson"

    @property
    def judged_severity(self) -> str:
        """The severity of the gates the overall yield judges: ``error``, or ``warning`` when the
        study names no error gate (its yield is then over its warning gates, never a vacuous 100 %)."""
        return "error" if "error" in self.study.severity else "warning"

    @property
    def error_columns(self) -> NDArray[np.bool_]:
        """Which gates make the overall yield: the error-severity ones, or every gate of the study
        when it names no error gate (:attr:`judged_severity`)."""
        return np.array([s == self.judged_severity for s in self.study.severity], dtype=bool)

    @property
    def sample_passed(self) -> NDArray[np.bool_]:
        """Per sample: every applicable error gate passed (and every gate could be evaluated)."""
        p = self.passed[:, self.error_columns]
        ok = np.all(np.isnan(p) | (p == 1.0), axis=1)
        out: NDArray[np.bool_] = ok & np.array([not e for e in self.errors], dtype=bool)
        return out

    def _error_margins(self) -> FloatArray:
        """Margins of the error gates; a gate failing without a margin (NaN value) is -inf, n/a is +inf."""
        m = self.margin[:, self.error_columns]
        p = self.passed[:, self.error_columns]
        return np.where(np.isnan(m), np.where(p == 0.0, -np.inf, np.inf), m)

    @property
    def worst_margin(self) -> FloatArray:
        """Per sample: the smallest margin over the error gates (-inf when one fails without a margin
        or the sample could not be evaluated, +inf when no error gate applies)."""
        filled = self._error_margins()
        if filled.shape[1] == 0:
            return np.full(len(self.index), np.inf)
        worst = filled.min(axis=1)
        worst[np.array([bool(e) for e in self.errors], dtype=bool)] = -np.inf
        return np.asarray(worst)

    def overall(self) -> Yield:
        """Yield of the error gates together."""
        ok = self.sample_passed
        return proportion(int(ok.sum()), ok.size, confidence=self.study.confidence, method=self.method)

    def gate_yield(self, j: int) -> Yield:
        """Yield of gate column ``j`` over the samples it applies to."""
        p = self.passed[:, j]
        have = ~np.isnan(p)
        return proportion(
            int((p[have] == 1.0).sum()), int(have.sum()), confidence=self.study.confidence, method=self.method
        )

    def sensitivity(self) -> list[dict[str, Any]]:
        """Spearman rank correlation of each parameter with the worst margin, ranked by |rho|.

        Returns
        -------
        list of dict
            ``{"path", "rho", "p_value", "gates": {id: rho}, "drives": id}``, strongest first
            (``drives``: the gate some sample fails that the parameter moves most, or None);
            rho is NaN when a parameter or the margin does not vary.
        """
        from scipy.stats import spearmanr

        worst = self.worst_margin

        def rho(x: FloatArray, y: FloatArray) -> tuple[float, float]:
            y = np.array(y, dtype=float)
            finite = np.isfinite(y)
            if finite.any():  # not evaluated (-inf) ranks below every margin, "no limit" (+inf) above
                y[np.isneginf(y)] = y[finite].min() - 1.0
                y[np.isposinf(y)] = y[finite].max() + 1.0
            ok = np.isfinite(x) & np.isfinite(y)
            x, y = x[ok], y[ok]
            if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
                return math.nan, math.nan
            r = spearmanr(x, y)
            return float(r.statistic), float(r.pvalue)

        out: list[dict[str, Any]] = []
        failing_ids = self._failing_gates()
        for j, p in enumerate(self.study.parameters):
            r, pv = rho(self.values[:, j], worst)
            gates = {
                gid: rho(self.values[:, j], self.margin[:, g])[0] for g, gid in enumerate(self.study.gates)
            }
            # the failing gate (some sample fails it) this parameter moves most: what it drives
            failing = {g: v for g, v in gates.items() if not math.isnan(v) and g in failing_ids}
            drives = max(failing, key=lambda g: abs(failing[g])) if failing else None
            out.append({"path": p.path, "rho": r, "p_value": pv, "gates": gates, "drives": drives})
        out.sort(key=lambda d: -abs(float(d["rho"])) if math.isfinite(float(d["rho"])) else 1.0)
        return out

    def _failing_gates(self) -> set[str]:
        """Gates that some sample fails."""
        return {gid for j, gid in enumerate(self.study.gates) if (self.passed[:, j] == 0.0).any()}

    def worst(self, count: int = 5) -> list[dict[str, Any]]:
        """The samples with the lowest worst margin: sample, gate, margin, values [SI]."""
        order = np.argsort(self.worst_margin, kind="stable")[:count]
        err = self.error_columns
        ids = [g for g, e in zip(self.study.gates, err, strict=True) if e]
        out = []
        margins = self._error_margins()
        for i in order:
            filled = margins[i]
            gate = ids[int(np.argmin(filled))] if ids and filled.min() < np.inf else None
            out.append(
                {
                    "sample": int(self.index[i]),
                    "gate": gate,
                    "margin": float(self.worst_margin[i]),
                    "passed": bool(self.sample_passed[i]),
                    "error": self.errors[i] or None,
                    "values": {p.path: float(self.values[i, j]) for j, p in enumerate(self.study.parameters)},
                }
            )
        return out

    def pareto(self) -> NDArray[np.bool_]:
        """Per sample: on the Pareto front of the study's two objectives among passing samples."""
        if len(self.study.objectives) != 2:
            return np.zeros(len(self.index), dtype=bool)
        cols = [self.objective(o.of) * (1.0 if o.goal == "min" else -1.0) for o in self.study.objectives]
        pts = np.stack(cols, axis=1)
        feasible = self.sample_passed & np.all(np.isfinite(pts), axis=1)
        front = np.zeros(len(self.index), dtype=bool)
        idx = np.flatnonzero(feasible)
        if idx.size == 0:
            return front
        order = idx[np.lexsort((pts[idx, 1], pts[idx, 0]))]
        best = np.inf
        for i in order:  # sorted by the first objective: a point is on the front if it improves the second
            if pts[i, 1] < best:
                front[i] = True
                best = pts[i, 1]
        return front

    def objective(self, of: str) -> FloatArray:
        """A gate's values or a parameter's values by name."""
        if of in self.study.gates:
            return np.asarray(self.value[:, self.study.gates.index(of)])
        paths = [p.path for p in self.study.parameters]
        return np.asarray(self.values[:, paths.index(of)])

    def to_dict(self) -> dict[str, Any]:
        """The documented JSON document (docs/json.md, ``ambdesign study --json``)."""
        from ambdesign import __version__
        from ambdesign.gates import definitions

        defs = definitions()
        s = self.study
        gates = {}
        for j, gid in enumerate(s.gates):
            y = self.gate_yield(j)
            d = defs[gid]
            gates[gid] = {
                **y.to_dict(),
                "severity": s.severity[j],
                "unit": d.unit,
                "sense": d.sense,
                "worst_margin": _nanmin(self.margin[:, j]),
            }
        doc: dict[str, Any] = {
            "ambdesign": __version__,
            "study": s.file,
            "spec": s.spec_label,
            "overrides": dict(s.overrides),
            "mode": s.mode,
            "samples": len(self.index),
            "sampler": s.sampler if s.mode == "montecarlo" else "grid",
            "seed": s.seed,
            "confidence": s.confidence,
            "interval": "wilson" if self.method == "wilson" else "clopper-pearson",
            "parameters": [p.to_dict() for p in s.parameters],
            "yield": {
                "overall": self.overall().to_dict(),
                "overall_of": {
                    "severity": self.judged_severity,
                    "gates": [g for g, c in zip(s.gates, self.error_columns, strict=True) if c],
                },
                "gates": gates,
            },
            "not_evaluated": int(sum(1 for e in self.errors if e)),
            "worst": self.worst(),
            "sensitivity": self.sensitivity(),
        }
        if s.objectives:
            front = self.pareto()
            doc["pareto"] = {
                "objectives": [{"of": o.of, "goal": o.goal} for o in s.objectives],
                "samples": [int(i) for i in self.index[front]],
            }
        return doc

    def table_columns(self) -> dict[str, Any]:
        """The per-sample table as named columns (SI): parameters, then per gate value/margin/passed."""
        cols: dict[str, Any] = {"sample": self.index}
        for j, p in enumerate(self.study.parameters):
            cols[p.path] = self.values[:, j]
        for j, gid in enumerate(self.study.gates):
            cols[f"{gid}.value"] = self.value[:, j]
            cols[f"{gid}.margin"] = self.margin[:, j]
            cols[f"{gid}.passed"] = self.passed[:, j]
        cols["passed"] = self.sample_passed
        cols["worst_margin"] = self.worst_margin
        cols["error"] = list(self.errors)
        return cols


def _nanmin(x: FloatArray) -> float:
    ok = x[~np.isnan(x)]
    return float(ok.min()) if ok.size else math.nan


def combine(study: Study, chunks: list[ChunkResult], *, method: Method = "wilson") -> StudyResult:
    """Join the chunks (in order) into one :class:`StudyResult`."""
    g, p = len(study.gates), len(study.parameters)

    def cat(name: str, width: int) -> FloatArray:
        parts = [getattr(c, name) for c in chunks]
        return np.concatenate(parts, axis=0) if parts else np.zeros((0, width))

    index = (
        np.concatenate([np.arange(c.start, c.start + len(c.errors)) for c in chunks])
        if chunks
        else (np.zeros(0, dtype=np.int64))
    )
    return StudyResult(
        study=study,
        index=index.astype(np.int64),
        values=cat("values", p),
        value=cat("value", g),
        limit=cat("limit", g),
        margin=cat("margin", g),
        passed=cat("passed", g),
        errors=tuple(e for c in chunks for e in c.errors),
        method=method,
    )


def table_bytes(result: StudyResult, suffix: str) -> bytes:
    """The per-sample table as Parquet (``.parquet``, pyarrow) or CSV (``.csv``) bytes."""
    from ambdesign.errors import AmbDesignError

    cols = result.table_columns()
    if suffix == ".csv":
        import csv
        import io

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        names = list(cols)
        w.writerow(names)
        for i in range(len(result.index)):
            w.writerow([_csv_cell(cols[n][i]) for n in names])
        return buf.getvalue().encode("utf-8")
    if suffix == ".parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise AmbDesignError(
                "--table: expected pyarrow for Parquet (pip install 'ambdesign[study]'), "
                "or a .csv file, instead received an ImportError"
            ) from None
        import io

        table = pa.table(
            {
                k: (pa.array(v) if not isinstance(v, list) else pa.array(v, pa.string()))
                for k, v in cols.items()
            }
        )
        sink = io.BytesIO()
        pq.write_table(table, sink)
        return sink.getvalue()
    raise AmbDesignError(f"--table: expected a file ending in .parquet or .csv, instead received {suffix!r}")


def _csv_cell(x: Any) -> str:
    if isinstance(x, str):
        return x
    if isinstance(x, np.bool_ | bool):
        return "1" if x else "0"
    if isinstance(x, np.integer | int):
        return str(int(x))
    return repr(float(x))
