# Design file: a paraboloid z = -s^2/2 (apex curvature 1) from lambda_par 0.85 on a disc of radius 0.8
# (reachable out to 1.342).  Expected: within 0.005 of the paraboloid after rigid alignment.
design: surface
name: design_paraboloid
material: {lambda_par: 0.85, thickness: 0.005}
target: {paraboloid: {curvature: 1.0}}
disc: 0.8
mesh: {edge: 0.02}
