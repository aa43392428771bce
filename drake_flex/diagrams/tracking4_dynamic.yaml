# Thesis chapter 4 tracking: flex2 + dynamic, r = sin(0.1 t) on both outputs
plant: flex2
n_modes: 2  # the thesis's two assumed modes
controller: dynamic
reference: {kind: sine, amplitude: [1.0, 1.0], frequency: [0.1, 0.1]}
dynamic: {K1: [100.0, 100.0], acceleration: filter}  # the thesis: ydd from its differentiating filter
