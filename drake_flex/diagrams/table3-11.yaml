# Thesis table 3-11: rigid2 + dynamic control (3.33-3.35), set II, step to (-pi, pi/2)
# Rows: K1 in 40, 80, 200 (times I), mu = 0.01, each without and with 10 N m
# on joint 1:  --set dynamic.K1=[80,80] --set disturbance.torque=[10,0]
# All rows: python scripts/reproduce_thesis.py --tables 3-11
plant: rigid2
controller: dynamic
initial_condition: {q: [-1.3962634015954636, 0.17453292519943295], v: [0.0, 0.0]}
dynamic: {K1: [40.0, 40.0], acceleration: filter}  # the thesis: ydd from its differentiating filter
