# Inverse design for a gel (material kind gel with a designed swelling): the isotropic in-plane stretch
# lambda(r), 1 at the centre, whose metric lambda^2 |dX|^2 is the paraboloid z = -s^2 / 2 of apex
# curvature 1 (the conformal factor: d ln r = d rho / f, lambda = f / r; morphsim/theory/revolution.py).  The gel
# shrinks outward, to 0.847 at the rim of the unit disc.  Expect a smooth paraboloidal cap; the
# validation table gives its distance to the target after rigid alignment, and
# `morphsim design scenes/designed_gel_paraboloid.yaml` draws the meridian over the target's.
name: designed_gel_paraboloid
material: {kind: gel, swelling: {target: {paraboloid: {curvature: 1.0}}}, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  cap: {center: [0.0, 0.0]}
solver: {precision: f64}
output: {every: 200, record: true}
