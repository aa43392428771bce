# Thesis table 4-3: flex1 + dynamic control (4.35-4.37), y: 0 -> 1 rad
# Rows: K1 in 50, 100, 400:  --set dynamic.K1=[100.0]
# All rows: python scripts/reproduce_thesis.py --tables 4-3
plant: flex1
controller: dynamic
dynamic: {K1: [50.0], acceleration: filter}  # the thesis: ydd from its differentiating filter
