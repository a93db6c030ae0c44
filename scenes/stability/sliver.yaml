# Stability case: sliver triangles.  mesh.min_angle 5 alone does not make slivers: Triangle's Delaunay
# refinement still gives a 27-28 deg minimum angle on the disc.  So the domain is a star polygon whose 8
# spikes have 3-degree tips (inner radius 0.35, tips at radius 1): the mesher cannot beat an input angle,
# and the narrow spikes, 3 to 4 boundary spacings long and less than one edge wide, fill with needle
# triangles (measured: minimum angle 3.0 deg, 14 % of the triangles below 10 deg).  Circle pattern at the
# centre: the spikes wind up as twisted strips on a cone.  Expect: converges.
name: stab_sliver
material: {lambda_par: 0.9, thickness: 0.01}
domain:
  polygon: [[0.3496, -0.017], [1.0, 0.0], [0.3496, 0.017], [0.2592, 0.2352], [0.7071, 0.7071], [0.2352, 0.2592],
            [0.017, 0.3496], [0.0, 1.0], [-0.017, 0.3496], [-0.2352, 0.2592], [-0.7071, 0.7071], [-0.2592, 0.2352],
            [-0.3496, 0.017], [-1.0, 0.0], [-0.3496, -0.017], [-0.2592, -0.2352], [-0.7071, -0.7071],
            [-0.2352, -0.2592], [-0.017, -0.3496], [0.0, -1.0], [0.017, -0.3496], [0.2352, -0.2592],
            [0.7071, -0.7071], [0.2592, -0.2352]]
mesh: {edge: 0.05, min_angle: 5}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
solver: {max_steps: 100000}
output: {every: 500, record: false}
