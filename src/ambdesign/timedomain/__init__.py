"""Time-domain checks (paper sec. 5): lift-off from the touchdown stop and disturbance rejection.

May import: the ground floor, ``magnets``, ``rotor``, ``axial`` and ``control``.
"""
