# Ours: flex2 with two modes under nonlinear model-predictive control at 100 Hz, y: 0 -> 1 rad on both joints
# Brisk weights (the LQR's with these bends the flexible link to 45% of its length) held by the bounds: the torques within 2 and 1 N m, the tip within 5% of the link's length
plant: flex2
controller: nmpc
n_modes: 2
duration: 5.0
nmpc:
  period: 0.01
  horizon: 20
  q_joint: [100.0, 100.0]
  q_rate: 20.0
  r: [1.0, 1.0]
  max_torque: [2.0, 1.0]
  max_tip_deflection: 0.05
