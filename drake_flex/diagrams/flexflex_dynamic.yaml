# Two flexible links under the dynamic controller on the same outputs, designed by the design rule
# (K1 = 40), both outputs 0 -> 0.5 rad, 10 s. The law runs integrated once (acceleration: none);
# dynamic.acceleration: filter runs the thesis's realization, whose filter is fast on this arm (see --poles)
plant: flexflex
controller: dynamic
duration: 10.0
