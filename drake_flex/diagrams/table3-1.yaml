# Thesis table 3-1: rigid2 + PD (3.2), set I, step to (-pi, pi/2), 10 s
# Rows: (kp, kd) in (25, 10), (100, 20), (400, 40), (900, 60), each without and with
# a 10 N m disturbance on joint 1, e.g.
#   --set pd.kp=[400,400] --set pd.kd=[40,40] --set disturbance.torque=[10,0]
# All rows: python scripts/reproduce_thesis.py --tables 3-1
plant: rigid2
controller: pd
initial_condition: {q: [-1.5707963267948966, 0.0], v: [0.0, 0.0]}
pd: {kp: [25.0, 25.0], kd: [10.0, 10.0]}
