# Ours: the lab rotary flexible link driven open loop by the voltage recorded on the real device
# (drake_flex/data/quanser_rotflex/square_wave.csv: 5 s at 500 Hz, a square wave of +-30 degrees
# on the servo angle under the lab's own controller), through the servo's voltage drive
# Compare with the record: python scripts/rotflex_replay.py
plant: rotflex
controller: open_loop
input:
  file: quanser_rotflex/square_wave.csv
  time_column: t_s
  column: [voltage_V]
  kind: command
  hold: zoh
actuators: {kind: dc_motor, drive: voltage}
n_modes: 3
log_period: 0.002
duration: 5.0
