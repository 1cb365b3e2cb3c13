"""The command-line interface (thin: parse options, call calculators, print)."""
