# Contact (issue 19): the cone of scenes/cone.yaml actuating under gravity on a table (contact.table, the
# plane z = 0).  Expect the cone standing on its rim, no vertex below the table by more than 1e-6 of the
# size (the penalty's bound; measured 1.07e-6 of the size 2), and summary.json's table_reaction equal to
# the weight (measured to 1e-9).
name: cone_on_table
material: {lambda_par: 0.9, thickness: 0.01}
domain: {disc: {radius: 1.0}}
mesh: {edge: 0.02}
patterns:
  A: {kind: circle, center: [0.0, 0.0], buckle: up}
loads: {gravity: [0.0, 0.0, -1.0e-6]}
contact: {table: {z: 0.0}}
solver: {precision: f64}
output: {every: 200, record: true}
