# Ours: the main command's diagram (diagrams/main.yaml) on a lab arm: flex2 on the geared DC motors of
# diagrams/flex2_geared_1khz.yaml, the law sampled at 1 kHz with one period of computation delay,
# reading 4096-count encoders and a root strain gauge (1e-6 noise) through the observer on its own
# model, y: 0 -> 1 rad through the prefilter, 15 s
# Why: the thesis's arm (elbow hub 1.1e-4 kg m^2, ideal torque) has no design at 1 kHz on a beam at
# 0.5% damping; with a geared motor's rotor at each joint the rule finds one. It judges the loop
# through the observer, whose model is damped at the 0.5% floor (an observer on the thesis's beam
# damping makes this loop unstable there). Through the observer the law with its differentiating
# filter needs mu 0.8 s and trails the reference model by 3.4e-3 rad per rad; the law integrated
# once (acceleration none), reading the observer's rate, keeps mu 0.32 s (6.2 dB, 33.7 deg) within
# 1e-3, so it is the lab's law here. The 10 s disturbance takes y out of the 2% band, and the
# observer's disturbance state finds the torque so that the law takes it up.
plant: flex2
controller: dynamic
dynamic: {K1: [100.0, 100.0], acceleration: none}
reference:
  prefilter: {enabled: true, T: 1.0, d: 1.0}
saturation: {enabled: true, limit: [0.2, 0.2]}
disturbance: {torque: [0.1, 0.0], start_time: 10.0}
control: {sample_period: 0.001, delay_periods: 1}
sensors: {kind: measured}
actuators:
  kind: dc_motor
  drive: torque
  motor:
    torque_constant: 0.0302
    back_emf_constant: 0.0302
    resistance: 0.299
    gear_ratio: 43.0
    efficiency: 0.81
    rotor_inertia: 1.42e-5
    voltage_limit: 24.0
    viscous_friction: 0.01
duration: 15.0
