# Monte Carlo: flex2 under computed torque (table 4-2 set-up), 2 s, payload mass and inertia drawn uniformly (200 runs)
# python scripts/sweep.py diagrams/sweeps/flex2_payload.yaml --out results/sweep_payload
base: table4-2
set:
  duration: 2.0
samples: 200
seed: 1
random:
  flex2.beam.payload_mass: !Uniform {min: 0.0, max: 0.5}
  flex2.beam.payload_inertia: !Uniform {min: 0.0, max: 2.0e-5}
