# Per-region thickness and modulus (issue 19): scenes/active_passive.yaml's LCE spiral stitched to passive
# material, the passive half half as thick and half as stiff (patterns.P.material: {thickness: 0.005, mu: 0.5};
# a passive pattern's own material gives only thickness, mu and density).  The passive half stays
# unstretched as before and bends 16 times more easily, so the straight crease sits in a softer frame: expect
# the active half's twisted cone and a more pliant passive half than in active_passive, strain p95 outside
# the blunted zones 1.1e-3 (measured; active_passive 1.5e-3).  The other way round frustrates: a passive half
# 3 times thicker and twice as stiff holds the active half off its metric along the crease (p95 5.1e-3,
# 4.9e-3 in the active half within 0.3 of the crease: measured, not shipped).
name: thin_passive
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: log_spiral, center: [0.0, 0.0], alpha: -0.9179413472132695, buckle: up}
  P: {kind: passive, material: {thickness: 0.005, mu: 0.5}}
interfaces:
  - {between: [A, P], family: plus, through: [0.5, 0.0]}
regions: {A: [0.0, 0.5], P: [0.0, -0.5]}
solver: {precision: f64}
output: {every: 200, record: true}
