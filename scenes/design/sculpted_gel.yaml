# Design file (issue 20): a target given as a mesh file, not a formula: scenes/design/sculpted.stl (an irregular
# outline with six random smooth bumps and +-0.002 noise, 2,400 facets, written once by
# tools/make_sculpted_target.py), from a gel's conformal swelling, sheet thickness 0.01.
# Numbers: docs/design_surface.md (python tools/design_surface.py sculpted_gel).
design: surface
name: sculpted_gel
material: {kind: gel, thickness: 0.01}
target: {mesh: sculpted.stl}
refine: {max_iter: 120}
