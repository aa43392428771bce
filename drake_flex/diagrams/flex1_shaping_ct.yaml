# Ours: flex1 under computed torque, the prefiltered step shaped by a ZV shaper for the closed loop's first flexible mode (1% beam damping)
# The shaper acts on the prefilter's input, so it shapes the whole
# trajectory; compare with --set reference.shaper.kind=none
plant: flex1
controller: ct
duration: 6.0
flex1:
  beam: {damping_ratios: [0.01]}
reference:
  prefilter: {enabled: true, T: 1.0, d: 0.9}
  shaper: {kind: zv}
