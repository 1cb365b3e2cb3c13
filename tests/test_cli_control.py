"""``ambdesign ltr`` and ``sweep``: out-of-range options are located errors (exit 2), the
sampled-loop verdicts reach the exit code."""

from __future__ import annotations

import pytest

from ambdesign.cli.app import main


def _run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    out = capsys.readouterr()
    return int(exc.value.code or 0), out.out + out.err


@pytest.mark.parametrize(
    ("args", "where"),
    [
        (("ltr", "--bandwidth", "inf"), "--bandwidth"),
        (("ltr", "--bandwidth", "nan"), "--bandwidth"),
        (("ltr", "--bandwidth", "6000"), "Nyquist"),
        (("ltr", "--recovery", "inf"), "--recovery"),
        (("ltr", "--recovery", "-1"), "--recovery"),
        (("sweep", "--to", "inf"), "--to"),
        (("sweep", "--from", "20", "--to", "10"), "--to"),
        (("sweep", "--to", "6000"), "Nyquist"),
        (("sweep", "--safety-factor", "0.5"), "--safety-factor"),
    ],
)
def test_out_of_range_options_exit_2(capsys: pytest.CaptureFixture[str], args: tuple[str, ...],
                                     where: str) -> None:
    code, text = _run(capsys, *args)
    assert code == 2
    assert where in text
    assert "Traceback" not in text
    assert len([ln for ln in text.splitlines() if ln.strip()]) == 1


def test_extreme_recovery_fails_as_numerically_unreliable(capsys: pytest.CaptureFixture[str]) -> None:
    code, text = _run(capsys, "ltr", "--recovery", "1e45")
    assert code == 1
    assert "NUMERICALLY UNRELIABLE" in text
    assert "x inf" not in text


def test_wide_bandwidth_fails_naming_rate_and_remedy(capsys: pytest.CaptureFixture[str]) -> None:
    code, text = _run(capsys, "ltr", "--bandwidth", "2000")
    assert code == 1
    assert "UNSTABLE" in text
    assert "would pass" in text
