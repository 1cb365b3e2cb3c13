"""The rigid rotor (paper sec. 2-3).

Its model (and the whirl modes of a stack of models), the stiffness bounds,
the Campbell diagram, the unbalance response and the run-up. May import: the ground floor and ``magnets``.
"""
