# Ours: flex1 under the hub PD, a 0.1 rad step shaped by a ZV shaper for the closed loop's first flexible mode (1% beam damping)
# The residual vibration (metrics.json) against the unshaped step:
#   --set reference.shaper.kind=none; zvd and ei are the robust shapers
plant: flex1
controller: pd
duration: 4.0
flex1:
  beam: {damping_ratios: [0.01]}
reference:
  target: [0.1]
  shaper: {kind: zv}
