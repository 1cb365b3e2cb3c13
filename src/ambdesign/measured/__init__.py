"""Readers of measured data files as instruments write them, at the edge of the package.

Holds one reader per format (CSV with units in its header, Universal File
Format dataset 58, MATLAB ``.mat``) for the plant's frequency response and the
actuator's force curve, through one bounded reading path
(:func:`ambdesign.io.read_limited`); it imports only the ground floor.
"""
