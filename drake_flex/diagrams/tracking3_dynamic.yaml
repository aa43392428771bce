# Thesis chapter 3 tracking figures: rigid2 + dynamic, r = sin t on both joints, from rest at q = 0
# The thesis gives no initial condition for these figures; with the 10 N m
# disturbance of its second figure:  --set disturbance.torque=[10,0]
plant: rigid2
controller: dynamic
initial_condition: {q: [0.0, 0.0], v: [0.0, 0.0]}
reference: {kind: sine, amplitude: [1.0, 1.0], frequency: [1.0, 1.0]}
dynamic: {K1: [40.0, 40.0], acceleration: filter}  # the thesis: ydd from its differentiating filter
