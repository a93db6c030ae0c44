"""The paper's pointwise maths, no mesh: materials and director patterns (``patterns``), compatibility at a
point (``compat``), traced interfaces and their closed forms (``interface``), exact cones (``cones``),
crease curvature (``curvature``), surfaces of revolution forward and inverse (``revolution``), design
targets (``targets``) and the twinned-spiral crease design (``crease_design``).

May import: ``morphsim.geometry``, ``morphsim.base``.  Angles in radians; alpha from the radial direction
to the director; n = cos(alpha) e_r + sin(alpha) e_theta about the pattern's own centre.
"""
