# Spin-up benchmark (Kane, Ryan and Banerjee 1987): a 10 m beam, EI = 1.4e4 N m^2, rho A = 1.2 kg/m, no tip mass, its hub spun up to 6 rad/s in 15 s
# The hub follows the profile exactly: computed torque on the joint angle
# (alpha = 0) with an exact model and a matching start keeps e = 0. The
# link's first clamped frequency, 3.8 rad/s, is below the final spin, so
# only geometric stiffening keeps it bounded: with
# --set flex1.beam.geometric_stiffening=false the run diverges (exit 3).
# The aluminium section 6.0 x 74.0 mm gives rho A and EI exactly.
# Other spins: --set reference.spin_rate=4 (or 10).
plant: flex1
controller: ct
duration: 20.0
n_modes: 4
flex1:
  alpha: 0.0
  hub_inertia: 100.0  # a prescribed hub: its inertia only sets the torque
  beam:
    length: 10.0
    density: 2700.0
    youngs_modulus: 69.0e9
    width: 0.006004766543539093
    thickness: 0.07401527456927534
    geometric_stiffening: true
reference:
  kind: spin_up
  spin_rate: 6.0
  spin_time: 15.0
initial_condition: {q: [0.0], v: [0.0]}
