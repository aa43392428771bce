# Gain table: flex2 + dynamic control around thesis table 4-4. With
# D1 = 2 sqrt(K1) the loop depends on K1 and mu only through sqrt(K1)/mu
# (K1 = 50 at mu = 0.01 is K1 = 200 at mu = 0.02), so the grid varies that
# one number: the fast loop's lag tau_f = 2 mu / sqrt(K1) from 0.5 to 8 ms
# at K1 = 100 (the design rule's default keeps tau_f at 2 ms).
# python scripts/sweep.py diagrams/sweeps/table4-4_gains.yaml --out results/sweep_gains
base: table4-4
grid:
  dynamic.K1[*]: [100.0]
  dynamic.mu: [0.0025, 0.005, 0.01, 0.02, 0.04]
