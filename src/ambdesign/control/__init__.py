"""The axial controller (paper sec. 4.2).

Riccati solvers, the LQG/LTR design, the small-gain robustness test, FRF
reading and fitting, export. May import: the ground floor, ``magnets``,
``rotor`` and ``axial``.
"""
