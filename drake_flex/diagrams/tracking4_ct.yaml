# Thesis chapter 4 tracking: flex2 + ct, r = sin(0.1 t) on both outputs
plant: flex2
n_modes: 2  # the thesis's two assumed modes
controller: ct
reference: {kind: sine, amplitude: [1.0, 1.0], frequency: [0.1, 0.1]}
ct: {kp: [100.0, 100.0], kd: [100.0, 100.0]}
