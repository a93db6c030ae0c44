# Stability case: very thin sheet, h = 0.001 of the disc radius (the cone of scenes/cone.yaml).
# Bending is 1000x weaker than the stretch of a unit strain over an edge: the stable step is set by the
# membrane, the slow bending modes make convergence long (many steps), the blunted tip is only ~0.01 wide.
# Expect: converges (FIRE), a cone of half-angle 58.6 deg; strain outside the blunted zone limited by the
# coarse mesh (edge 0.04 >> h: the faceted mesh cannot bend smoothly on the scale of h).
name: stab_thin
material: {lambda_par: 0.9, thickness: 0.001}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.04}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {max_steps: 100000}
output: {every: 500, record: false}
