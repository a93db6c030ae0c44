# Fig. 10d-f (multi-region): three concentric-circle patterns centred at radius 0.5 at 90, 210 and 330
# degrees, separated by the three straight rays from the origin at 150, 270 and 30 degrees (each the
# perpendicular bisector of two centres, the degenerate hyperbola of the "orthogonal" family, traced
# from [0, 0] with towards: [x, y]).  Each 120-degree sector actuates to part of a cone (tip up); the
# junction of the three creases has its own angle deficit (each sector's corner shrinks from 120 to
# 111.8 degrees: deficit 24.5 degrees), so it makes a fourth, blunter tip at the origin.  Multistable
# (each tip up or down); all buckle: up selects the three cone tips up, and the junction tip then points
# down: a pit, the sheet rising from it towards the three tips.
name: three_circles
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: circle, center: [0.0, 0.5], buckle: up}
  B: {kind: circle, center: [-0.4330127018922193, -0.25], buckle: up}
  C: {kind: circle, center: [0.4330127018922193, -0.25], buckle: up}
interfaces:
  - {between: [A, B], family: orthogonal, through: [0.0, 0.0], towards: [-0.8660254037844386, 0.5]}
  - {between: [B, C], family: orthogonal, through: [0.0, 0.0], towards: [0.0, -1.0]}
  - {between: [C, A], family: orthogonal, through: [0.0, 0.0], towards: [0.8660254037844386, 0.5]}
solver: {precision: f64}
output: {every: 200, record: true}
