# Ours: the lab rotary flexible link, a 0.5 rad step of the servo angle under joint PD on the
# encoder's angle, commanding the servo's voltage drive through its 10 V limit (as the vendor's labs)
plant: rotflex
controller: pd
pd: {kp: [20.0], kd: [1.0]}
actuators: {kind: dc_motor, drive: voltage}
reference: {target: [0.5]}
duration: 3.0
