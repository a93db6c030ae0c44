# The sheet and its programmed director from a data file (mesh.file, kind: data): scenes/data/circle_disc.vtu
# holds a unit disc of 8,700 triangles with the cell data director_angle = atan2(y, x) + pi/2 at each
# centroid (the concentric-circle pattern, written by tools/make_data_examples.py), as MorphoShell takes
# its per-element director from its input mesh.  lambda_par comes from the material; each shared edge
# takes the mean of its two cells' lengths (model.metric: centroid keeps each cell's own metric).  Expect the cone of scenes/cone.yaml: half-angle arcsin(lambda_par /
# lambda_perp) = 58.6 degrees, tip up at the given centre.  tests/test_data.py checks the cone angle at
# edge 0.02 within 0.05 degrees.
name: data_circle
material: {lambda_par: 0.9, thickness: 0.01}
mesh: {file: data/circle_disc.vtu}
patterns:
  A: {kind: data, center: [0.0, 0.0], buckle: up}
solver: {precision: f64}
output: {every: 200, record: true}
