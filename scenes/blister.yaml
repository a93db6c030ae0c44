# A uniform pressure (issue 19, loads.pressure): a passive disc of radius 1 clamped along its whole rim
# (constraints: clamp: boundary, the rim and the ring of triangles along it) bulges under a pressure p from
# below.  In the small-deflection limit the clamped plate's centre rises by p a^4 / (64 D), D = mu h^3 / 3
# (Kirchhoff: 0.094 at this p; tests/test_experiment.py checks the limit at p = 1e-8 within 10 %); at this
# pressure the centre rises by two thicknesses and stretching stiffens the blister: expect a dome 0.022 high
# (measured 0.0222), summary.json's pressure (the volume under the sheet, 0.0279, and the pressure's total
# force p pi) and the clamp reaction equal to minus that force (measured to 6e-8).
name: blister
material: {kind: passive, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  P: {kind: passive, buckle: none}
constraints:
  - {clamp: boundary}
loads: {pressure: 2.0e-6}
model: {stretch: neo_hookean}
solver: {precision: f64}
output: {every: 200, record: true}
