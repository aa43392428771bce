# Ours: flex2 under LQR (Drake's LinearQuadraticRegulator on the arm linearised about the target), y: 0 -> 1 rad
# The weights are lqr.* (q_joint, q_deflection, q_rate, r)
plant: flex2
controller: lqr
