# Stability case: thick sheet, h = 0.1 of the disc radius (2.5 edges).  Bending dominates the stable step
# (hinge stiffness ~ h^3 / edge^2 against mass ~ h edge^2: omega^2 ~ h^2 / edge^4, 6x the membrane's here).
# Expect: converges to a strongly blunted cone; the blunted zone (10 h = 1.0) covers the whole disc, so the
# strain "outside the blunted zones" is empty (the table reports the strain over all triangles instead).
name: stab_thick
material: {lambda_par: 0.9, thickness: 0.1}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {max_steps: 100000}
output: {every: 500, record: false}
