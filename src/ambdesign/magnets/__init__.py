"""Permanent-magnet ring bearings (paper sec. 3).

Ring fields and forces (closed form), elliptic integrals, the magpylib
reference, bearing totals. May import: the ground floor only.
"""
