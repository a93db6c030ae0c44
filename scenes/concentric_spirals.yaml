# Fig. 7c/d: concentric log-spiral (alpha = 1) and circle (alpha = pi/2) patterns, both centred at the
# origin.  Their twinning interfaces degenerate to log-spirals from the centre; the "orthogonal" family
# (tangent at (1 + pi/2)/2 + pi/2 = 2.856 rad from e_r, nearly radial) through [0.5, 0], continued
# through the centre by the assembly, gives two arms from the centre to the rim.  The continued arm is
# the first one rotated by about -46 degrees (set by where the tracer's last samples fall before the
# centre, not by the physics; a second interface through [-0.5, 0] would add two more arms), so the two
# regions are a 46-degree spiral wedge A (spiral) and the 314-degree rest B (circle).  Each region alone
# would be a piece of its own cone (different cone angles, A twisted); the centre is one tip shared by
# both.  buckle: up selects the tip up.
# The traced arms keep integrator samples down to 1e-6 from the centre, where they still wind; the
# assembly replaces the samples within one mesh edge of the centre by a straight chord into it (and the
# centre is a mesh vertex), so the mesh has no edges shorter than about edge / 2 there.
name: concentric_spirals
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [0.0, 0.0], alpha: 1.0, buckle: up}
  B: {kind: circle, center: [0.0, 0.0], buckle: up}
interfaces:
  - {between: [A, B], family: orthogonal, through: [0.5, 0.0]}
regions: {A: [0.614, -0.335], B: [-0.5, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
