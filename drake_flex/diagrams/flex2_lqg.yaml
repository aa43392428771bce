# Ours: flex2 under LQG (the LQR on a steady-state Kalman filter's estimate from hub encoders and a root strain gauge, with seeded noise), y: 0 -> 1 rad
# The weights are lqg.*, and the sensors lqg.encoder_std, lqg.strain_std, lqg.seed (q_joint, q_deflection, q_rate, r); the sensor noise runs on the Python systems (no symbolic form), so this run is slow
plant: flex2
controller: lqg
