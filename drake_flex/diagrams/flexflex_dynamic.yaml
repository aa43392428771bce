# Two flexible links under the dynamic controller on the same outputs, designed by the design rule
# (K1 = 40), both outputs 0 -> 0.5 rad, 10 s. The rule's filter is fast on this arm (see --poles):
# dynamic.acceleration: exact runs the same law with the plant's exact acceleration in under a second
plant: flexflex
controller: dynamic
duration: 10.0
