# Thesis table 3-8: rigid2 + localization (3.17-3.24), set II, step to (-pi, pi/2)
# Rows: gain pairs (K1, K2) in (100, 200), (200, 400), (400, 800),
# read as k = D(q) diag(K1, K2); each without and with 10 N m on joint 1:
#   --set loc.K=[200,400] --set disturbance.torque=[10,0]
# All rows: python scripts/reproduce_thesis.py --tables 3-8
plant: rigid2
controller: loc
initial_condition: {q: [-1.3962634015954636, 0.17453292519943295], v: [0.0, 0.0]}
loc: {K: [100.0, 200.0]}
