# Design file (issue 20): two off-axis Gaussian bumps (heights 0.2 and 0.12 at (0.4, 0.1) and (-0.35, -0.35))
# on the unit disc from an LCE director field at lambda_par 0.85, sheet thickness 0.01.
# Numbers: docs/design_surface.md (python tools/design_surface.py bumps_lce).  Edge 0.08: at 0.05 the direct LCE fit
# (local/global + smoothing, 3,000 iterations) was worse (single start: bumps refused, 16 % beyond the stretches; saddle 16 % off; two starts: saddle refined 2.1 %).
design: surface
name: bumps_lce
material: {kind: lce, lambda_par: 0.85, thickness: 0.01}
target: {height: "0.2*exp(-((x-0.4)**2 + (y-0.1)**2)/0.18) + 0.12*exp(-((x+0.35)**2 + (y+0.35)**2)/0.12)", domain: {disc: {radius: 1.0}}}
mesh: {edge: 0.08}
refine: {max_iter: 120}
