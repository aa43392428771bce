# Thesis table 3-4: rigid2 + computed torque (3.10-3.14), set I, prefiltered step
# Rows: prefilter T in 0.125, 0.5, 1 s (d = 0.9) with lambda = 10/T, xi = 0.7,
# (Kp, Kd) = (lambda^2, 2 xi lambda); each without and with 10 N m on joint 1:
#   --set reference.prefilter.T=0.5 --set ct.kp=[400,400] --set ct.kd=[28,28]
# All rows: python scripts/reproduce_thesis.py --tables 3-4
plant: rigid2
controller: ct
initial_condition: {q: [-1.5707963267948966, 0.0], v: [0.0, 0.0]}
ct: {kp: [6400.0, 6400.0], kd: [112.0, 112.0]}
reference:
  prefilter: {enabled: true, T: 0.125, d: 0.9}
