# Design file (issue 20): two off-axis Gaussian bumps (heights 0.2 and 0.12 at (0.4, 0.1) and (-0.35, -0.35))
# on the unit disc from a gel's conformal swelling, sheet thickness 0.01.
# Numbers: docs/design_surface.md (python tools/design_surface.py bumps_gel).
design: surface
name: bumps_gel
material: {kind: gel, thickness: 0.01}
target: {height: "0.2*exp(-((x-0.4)**2 + (y-0.1)**2)/0.18) + 0.12*exp(-((x+0.35)**2 + (y+0.35)**2)/0.12)", domain: {disc: {radius: 1.0}}}
mesh: {edge: 0.05}
refine: {max_iter: 120}
