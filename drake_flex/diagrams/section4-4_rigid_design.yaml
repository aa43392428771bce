# Thesis section 4.4: dynamic control designed on the rigid model (y = q) on flex1: diverges
# Expected: exit status 3, metrics.json with stable: false and diverged_at;
# the flexible design with the same gains (--ctrl dynamic) is stable.
plant: flex1
controller: rigid-dynamic
dynamic: {K1: [100.0]}
