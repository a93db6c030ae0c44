# Programmed curvature (issue 19): a strip with no metric change (abar = I) and the second fundamental form
# bbar = kappa e1 e1 (curvature: [b11, b12, b22], 1 / length) curls about the y axis into a cylinder of
# radius 1 / kappa = 1, towards +z (positive curvature bends towards +z; buckle defaults to auto: the side
# the curvature bends to).  Expect a half-turn of a cylinder (3 rad), strain near 0 (measured at edge 0.04:
# radius 1.0003, strain p95 2.6e-5); tests/test_curvature_rest.py checks the fit.
name: curl_strip
material: {lambda_par: 1.0, lambda_perp: 1.0, thickness: 0.01}
domain: {rectangle: {width: 3.0, height: 0.5}}
mesh: {edge: 0.02}
patterns:
  A: {kind: uniform, angle: 0.0, curvature: [1.0, 0.0, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
