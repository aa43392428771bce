# Ours: flex1 with a 0.2 kg payload under dynamic control whose model believes 20% more payload
# Robustness: compare with --set model_error.payload_mass_scale=1.0 (the exact model).
plant: flex1
controller: dynamic
flex1:
  beam: {payload_mass: 0.2, payload_inertia: 0.002}
dynamic: {K1: [100.0]}
model_error: {payload_mass_scale: 1.2, payload_inertia_scale: 1.2}
