# Programmed curvature from a data file (issue 19): scenes/curl_strip.yaml's strip as MorphoShell would give
# it, a mesh whose cells carry the metric (a11, a12, a22) = (1, 0, 1) and the curvature (b11, b12, b22) =
# (1, 0, 0) (scenes/data/curl_cells.vtu, written by tools/make_data_examples.py; the cell names in
# docs/data_files.md).  Expect the same half-turn of the cylinder of radius 1 towards +z (buckle: auto, the
# data kind's default), strain near 0.
name: data_curl_strip
material: {kind: passive, thickness: 0.01}
mesh: {file: data/curl_cells.vtu}
patterns:
  A: {kind: data}
solver: {precision: f64}
output: {every: 200, record: true}
