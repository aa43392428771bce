# Ours: flex1 with two modes under nonlinear model-predictive control at 100 Hz, y: 0 -> 1 rad
# The LQR's weights over a 0.2 s horizon, the torque within 5 N m and the tip within 1% of the link's length
plant: flex1
controller: nmpc
n_modes: 2
duration: 4.0
nmpc:
  period: 0.01
  horizon: 20
  max_torque: [5.0]
  max_tip_deflection: 0.01
