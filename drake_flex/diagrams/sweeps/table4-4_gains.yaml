# Gain table: flex2 + dynamic control, K1 on both joints and mu (thesis table 4-4 and around it)
# python scripts/sweep.py diagrams/sweeps/table4-4_gains.yaml --out results/sweep_gains
base: table4-4
grid:
  dynamic.K1[*]: [50.0, 100.0, 200.0, 400.0]
  dynamic.mu: [0.01, 0.02]
