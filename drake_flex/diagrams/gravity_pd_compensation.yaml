# Ours: rigid2 in a vertical plane (g = 9.81) under PD with gravity compensation (3.9), set I
# Without compensation the steady error is kp^-1 g(q_f):  --set pd.gravity_compensation=false
plant: rigid2
controller: pd
rigid2: {gravity: 9.81}
pd: {kp: [100.0, 100.0], kd: [20.0, 20.0], gravity_compensation: true}
