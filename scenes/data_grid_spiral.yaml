# A director angle sampled on a regular grid (kind: data with a .npy file): scenes/data/spiral_angle.npy
# holds atan2(y, x) + 1.2 on 101 x 101 points over [-1.05, 1.05]^2 (tools/make_data_examples.py),
# interpolated between samples through (cos 2 psi, sin 2 psi).  Expect the surface of
# `kind: log_spiral, alpha: 1.2` (scenes/field_spiral.yaml): a cone with its tip up at the origin, blunted
# over about ten thicknesses; the grid's interpolation blurs the director only within a grid cell
# (0.021) of the centre, inside the blunted zone.
name: data_grid_spiral
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: data, file: data/spiral_angle.npy, grid: {x: [-1.05, 1.05], y: [-1.05, 1.05]}, center: [0.0, 0.0], buckle: up}
solver: {precision: f64}
output: {every: 200, record: true}
