# The main command's run: flex2 + dynamic control (K1 = 100, mu = 0.01, the law integrated once: it reads y and ydot only), y: 0 -> 1 rad, 10 s
# Same as: python scripts/run_diagram.py --plant flex2 --ctrl dynamic
plant: flex2
controller: dynamic
dynamic: {K1: [100.0, 100.0], mu: 0.01}
