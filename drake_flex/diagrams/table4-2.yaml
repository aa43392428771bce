# Thesis table 4-2: flex2 + computed torque on the redefined output (4.10), y: 0 -> 1 rad
# Rows: (Kp, Kd) in (50, 50), (100, 100), (400, 400):  --set ct.kp=[100.0, 100.0] --set ct.kd=[100.0, 100.0]
# The step goes through the prefilter T = 1 s, d = 0.9 (fits the thesis's
# t_s = 5 s). A raw step (--no-prefilter) is stable too, with peak torques
# that grow with kp as the thesis's do (2.4, 4.9, 19 N m: --no-prefilter --kp K --kd K).
# All rows: python scripts/reproduce_thesis.py --tables 4-2
plant: flex2
n_modes: 2  # the thesis's two assumed modes
controller: ct
ct: {kp: [50.0, 50.0], kd: [50.0, 50.0]}
reference:
  prefilter: {enabled: true, T: 1.0, d: 0.9}
