# Ours: the lab rotary flexible link with its hub on the servo angle recorded on the real device
# (drake_flex/data/quanser_rotflex/square_wave.csv), a cubic spline through the encoder's samples:
# the link's deflection answers the measured hub motion, whatever the servo and its controller did
# Compare with the record: python scripts/validation_report.py
plant: rotflex
controller: open_loop
input:
  file: quanser_rotflex/square_wave.csv
  time_column: t_s
  column: [theta_rad]
  kind: motion
  hold: cubic
n_modes: 3
log_period: 0.002
duration: 5.0
