# Fig. 7c/d: concentric log-spiral (alpha = 1) and circle (alpha = pi/2) patterns, both centred at the
# origin.  Their twinning interfaces degenerate to log-spirals from the centre; the "orthogonal" family
# (tangent at (1 + pi/2)/2 + pi/2 = 2.856 rad from e_r, nearly radial) through [0.5, 0], continued
# through the centre by the assembly, gives two arms from the centre to the rim.  The continued arm is
# the first one rotated by about -46 degrees (set by where the tracer's last samples fall before the
# centre, not by the physics; a second interface through [-0.5, 0] would add two more arms), so the two
# regions are a 46-degree spiral wedge A (spiral) and the 314-degree rest B (circle).  Each region alone
# would be a piece of its own cone (different cone angles, A twisted); the centre is one tip shared by
# both.  buckle: up selects the tip up.
# KNOWN LIMITATION (mesh/assembly, not this scene): the traced arm keeps its last samples down to 1e-6
# from the centre, where it winds 2.7 rad (log-spiral 16 deg off the radius); the mesher keeps those
# corners, so the mesh has edges of 1e-4 next to the centre, a stable time step of 6e-7 and the run does
# not converge in any reasonable time.  max_steps is capped so that it fails fast; remove the cap once
# curves are trimmed to a straight last segment into a centre.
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
solver: {backend: taichi, precision: f64, max_steps: 30000}
output: {every: 200, record: true}
