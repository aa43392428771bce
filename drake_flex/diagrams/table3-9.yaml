# Thesis table 3-9: rigid2 + localization (3.17-3.24), set III, step to (-pi, pi/2)
# Rows: gain pairs (K1, K2) in (100, 200), (200, 400), (400, 800), (1000, 1000),
# read as k = D(q) diag(K1, K2); each without and with 10 N m on joint 1:
#   --set loc.K=[200,400] --set disturbance.torque=[10,0]
# All rows: python scripts/reproduce_thesis.py --tables 3-9
plant: rigid2
controller: loc
initial_condition: {q: [0.0, 0.0], v: [0.0, 0.0]}
loc: {K: [100.0, 200.0]}
