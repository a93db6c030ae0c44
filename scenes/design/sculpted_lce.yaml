# Design file (issue 20): a target given as a mesh file, not a formula: scenes/design/sculpted.stl (an irregular
# outline with six random smooth bumps and +-0.002 noise, 2,400 facets, written once by
# tools/make_sculpted_target.py), from an LCE director field at lambda_par 0.85, sheet thickness 0.01.
# Numbers: docs/design_surface.md (python tools/design_surface.py sculpted_lce).
design: surface
name: sculpted_lce
material: {kind: lce, lambda_par: 0.85, thickness: 0.01}
target: {mesh: sculpted.stl}
refine: {max_iter: 120}
