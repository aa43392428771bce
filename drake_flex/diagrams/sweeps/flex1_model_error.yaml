# Robustness: flex1 + dynamic control, the controller's payload error and a disturbance drawn at random
# python scripts/sweep.py diagrams/sweeps/flex1_model_error.yaml --out results/sweep_model_error
base: flex1_wrong_model
samples: 50
seed: 7
random:
  model_error.payload_mass_scale: !Uniform {min: 0.5, max: 1.5}
  model_error.payload_inertia_scale: !Uniform {min: 0.5, max: 1.5}
  disturbance.torque[0]: !Gaussian {mean: 0.0, stddev: 0.2}
  initial_condition.q[0]: !Uniform {min: -0.1, max: 0.1}
