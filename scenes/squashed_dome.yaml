# Contact between two glass slides (issue 19): the dome of scenes/curved_cap.yaml (the stereographic gel
# swelling with curvature -1: a spherical cap of radius 1 and height 0.4, its centre below) actuating
# between two slides, the lower the plane z = 0 and the upper one moving down with the actuation from the
# domain's size above it to a gap of 0.25.  Expect the cap squashed: every vertex within the gap to 1e-6 of
# the size (the finish stiffens the penalty until it is), the two slides' forces equal and opposite
# (summary.json's slides: lower, upper), the strain not judged (the slides hold the sheet off its
# programmed metric).
name: squashed_dome
material: {kind: gel, swelling: "1 / (1 + r**2 / 4)", thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  cap: {center: [0.0, 0.0], curvature: -1.0}
contact: {slides: {gap: 0.25}}
solver: {precision: f64}
output: {every: 200, record: true}
