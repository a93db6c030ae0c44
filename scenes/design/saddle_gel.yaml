# Design file (issue 20): the saddle z = 0.2 (x^2 - y^2) on the unit disc from a gel's conformal swelling,
# sheet thickness 0.01; the direct pattern, then the adjoint refinement through the Newton equilibrium.
# Numbers: docs/design_surface.md (python tools/design_surface.py saddle_gel).
design: surface
name: saddle_gel
material: {kind: gel, thickness: 0.01}
target: {height: "0.2*(x**2 - y**2)", domain: {disc: {radius: 1.0}}}
mesh: {edge: 0.05}
refine: {max_iter: 120}
