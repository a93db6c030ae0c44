"""Scene -> equilibrium: assemble (trace, mesh, programmed metric, model, initial shape), the coarse start
(``coarse``) and the run's strategy with its outputs (``run``: coarse -> fine, stages, Newton finish).

May import: ``morphsim.solvers``, ``morphsim.sim`` and below.
"""
