"""Units where issue 16 found them refused: a structural mode's receptance, ltr/sweep frequency options."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from ambdesign.units import to_si


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "ambdesign", *args], capture_output=True, text=True,
                          check=False)


@pytest.mark.parametrize(("text", "si"), [("1e-4 m/A", 1e-4), ("20 um/A", 2e-5), ("0.1 mm/A", 1e-4)])
def test_receptance_with_units(text: str, si: float) -> None:
    """m/A is length / current (docs/spec.md's own example "1e-4 m/A")."""
    assert to_si(text, "receptance") == pytest.approx(si, rel=1e-12)


def test_structural_mode_gain_in_m_per_a(tmp_path: Path, fan_path: Path, write_spec: Any) -> None:
    text = fan_path.read_text(encoding="utf-8").replace(
        "  source: identified",
        '  source: identified\n  structural_modes:\n    - {frequency: 200 Hz, damping_ratio: 0.02, '
        'gain: "1e-4 m/A"}',
    )
    spec = write_spec(tmp_path, text)
    from ambdesign.spec import load_spec

    (mode,) = load_spec(spec).plant.structural_modes
    assert mode.gain == pytest.approx(1e-4, rel=1e-12)


def test_ltr_bandwidth_takes_units() -> None:
    """`--bandwidth "50 Hz"` is the same design as `--bandwidth 50` (a number is SI: Hz)."""
    with_units = json.loads(_run("ltr", "--bandwidth", "50 Hz", "--json", "-").stdout)
    plain = json.loads(_run("ltr", "--bandwidth", "0.05 kHz", "--json", "-").stdout)
    number = json.loads(_run("ltr", "--bandwidth", "50", "--json", "-").stdout)
    c = [d["results"]["controller"] for d in (with_units, plain, number)]
    assert c[0]["bandwidth"] == c[1]["bandwidth"] == c[2]["bandwidth"] == 50.0
    assert c[0]["closed_loop_poles"] == c[2]["closed_loop_poles"]
    bad = _run("ltr", "--bandwidth", "5 mm")
    assert bad.returncode == 2
    assert "--bandwidth: expected a frequency" in bad.stderr
    assert "Traceback" not in bad.stderr
