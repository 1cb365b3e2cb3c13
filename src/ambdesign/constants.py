"""Physical constants, one place for the whole package.

The values are those of :mod:`scipy.constants` (CODATA 2022 for mu_0; the
conventional standard gravity, exact). They are written here rather than
imported because ``import scipy.constants`` pulls in scipy's array-API layer
and costs about 0.2-0.3 s, more than a quarter of the start-up budget of
``ambdesign check``; ``tests/test_constants.py`` asserts they equal scipy's
to the last bit.
"""

from __future__ import annotations

from typing import Final

#: vacuum magnetic permeability mu_0 [N/A^2] (CODATA 2022, scipy.constants.mu_0).
MU_0: Final = 1.25663706127e-6

#: standard acceleration of gravity g [m/s^2] (3rd CGPM 1901, exact; scipy.constants.g).
GRAVITY: Final = 9.80665
