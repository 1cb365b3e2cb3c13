"""The active axial bearing (paper sec. 4.1).

Actuator force law and its fit, the axial budget, the plant from physics and
identified. May import: the ground floor, ``magnets`` and ``rotor``.
"""
