# Ours: flex2 + dynamic control; the payload grows from 0.251 kg to 0.5 kg at t = 3 s, unknown to the controller
# The controller keeps the nominal model; the plant switches its payload terms
# in the same mode basis (no impact modelled). Compare with main.yaml.
plant: flex2
controller: dynamic
dynamic: {K1: [100.0, 100.0]}
payload_change: {time: 3.0, mass: 0.5, inertia: 2.0e-5}
