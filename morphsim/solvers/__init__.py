"""Integrators over a Model: dynamic relaxation with the actuation ramp (``relax``: FIRE, kinetic or viscous
damping, the stable step, convergence and the blow-up guard) and the shifted Newton finish (``newton``).

May import: ``morphsim.sim`` and below.
"""
