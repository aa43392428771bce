# Two flexible links under computed torque on y_i = theta_i + alpha_i w_i(l_i) / l_i (alpha = 0.4 each,
# below the joint alpha* = 0.454 of the undamped zero dynamics), both outputs 0 -> 0.5 rad through the
# prefilter (T = 1 s), 10 s
plant: flexflex
controller: ct
duration: 10.0
reference:
  prefilter: {enabled: true, T: 1.0}
