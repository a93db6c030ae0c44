# A swelling gel (material kind gel) with the in-plane stretch of a stereographic projection,
# swelling = 1 / (1 + r^2 / (4 R^2)) with R = 1: the programmed metric swelling^2 (dx^2 + dy^2) is the
# round sphere's of radius R, pulled back by the stereographic projection from the north pole onto the
# plane tangent at the south pole (Gaussian curvature -Laplacian(ln swelling) / swelling^2 = 1 / R^2).
# Expect the unit disc to actuate to a spherical cap of radius 1 (polar angle 2 atan(1/2) = 53.1 degrees),
# strain-free; tests/test_materials.py checks it against the exact cap.  A gel's thickness swells with
# it (h * swelling).  No director, so the pattern has no kind; its centre is the origin of r.
name: gel_cap
material: {kind: gel, swelling: "1 / (1 + r**2 / 4)", thickness: 0.005}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  cap: {center: [0.0, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
