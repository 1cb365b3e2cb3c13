"""ambdesign.constants are scipy.constants, to the last bit."""

from __future__ import annotations

import scipy.constants

from ambdesign import constants


def test_constants_equal_scipy() -> None:
    assert scipy.constants.mu_0 == constants.MU_0
    assert scipy.constants.g == constants.GRAVITY
