# Ours: flex1 with a 0.2 kg payload under computed torque whose model believes half the payload
# The exact linearization no longer cancels the dynamics; compare with
#   --set model_error.payload_mass_scale=1.0 --set model_error.payload_inertia_scale=1.0
plant: flex1
controller: ct
flex1:
  beam: {payload_mass: 0.2, payload_inertia: 0.002}
ct: {kp: [100.0], kd: [100.0]}
reference:
  prefilter: {enabled: true, T: 1.0, d: 0.9}
model_error: {payload_mass_scale: 0.5, payload_inertia_scale: 0.5}
