# Design file (issue 20): the saddle z = 0.2 (x^2 - y^2) on the unit disc from an LCE director field at lambda_par 0.85 (lambda_perp 0.85^-1/2),
# sheet thickness 0.01; the direct pattern, then the adjoint refinement through the Newton equilibrium.
# Numbers: docs/design_surface.md (python tools/design_surface.py saddle_lce).  Edge 0.08: at 0.05 the direct LCE fit
# (local/global + smoothing, 3,000 iterations) was worse (single start: bumps refused, 16 % beyond the stretches; saddle 16 % off; two starts: saddle refined 2.1 %).
design: surface
name: saddle_lce
material: {kind: lce, lambda_par: 0.85, thickness: 0.01}
target: {height: "0.2*(x**2 - y**2)", domain: {disc: {radius: 1.0}}}
mesh: {edge: 0.08}
refine: {max_iter: 120}
