# Programmed metric and curvature together (issue 19): the gel cap's stereographic swelling (the sphere of
# radius c R0 = 1, as scenes/gel_cap.yaml) with curvature: 1.0, bbar = abar / R, the sphere's own second
# fundamental form: a compatible pair, so the sheet has a strain-free and bending-free state.  No buckle:
# is given: the sign of the curvature picks the side (1.0: a bowl, the sphere's centre above; -1.0: a dome).
# Expect the spherical cap of radius 1 (measured at edge 0.04: radius 1.00005, RMS 9e-6 from the sphere,
# strain p95 4.5e-5, against 1.5e-4 for the flat rest angles of gel_cap).
name: curved_cap
material: {kind: gel, swelling: "1 / (1 + r**2 / 4)", thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  cap: {center: [0.0, 0.0], curvature: 1.0}
solver: {precision: f64}
output: {every: 200, record: true}
