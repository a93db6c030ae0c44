"""Plane geometry of the reference sheet: domains (disc, rectangle, ellipse, polygon), polylines and
closest points, point location in triangles, rigid alignment, and the conforming mesher (Triangle).

The mesher lives here, not in ``sim``: it triangulates a plane domain with curves, and the scene layer needs
its mesh-file outline (``boundary_loop``) to validate ``mesh.file`` without building a model.

May import: ``morphsim.base``.  Lengths in the scene's unit; points (n, 2) float64, triangles (m, 3) int32.
"""
