# Design file for `morphsim design scenes/design/sphere.yaml`: the axisymmetric LCE director whose metric is a
# sphere of radius 1.5 (lambda_par 0.85, lambda_perp 0.85^-1/2), on a disc of radius 0.8 (reachable out to
# 1.453, where f/r reaches lambda_par and the director turns circumferential).  Expected: a spherical cap
# within 0.005 R of the sphere after rigid alignment (measured in tests/test_design.py: 0.0024 R).
design: surface
name: design_sphere
material: {lambda_par: 0.85, thickness: 0.005}
target: {sphere: {radius: 1.5}}
disc: 0.8
mesh: {edge: 0.02}
