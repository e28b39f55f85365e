# The SDOF rotor-mount system as the consistent formulation reduces it:
#   d/dt[(1 - eps sin^2 g) q'] + delta q = 0, i.e. coefficient 1 where eq 29 has 3/2,
# on the same grid as problems/figure6.yaml, to chart the two side by side.
name: figure6-consistent
description: Stability chart of the consistent SDOF equation d/dt[(1 - eps sin^2 g) q'] + delta q = 0
formulation: consistent
sdof: {delta: 1.0, eps: 0.0}       # base values; both axes are charted
analysis:
  kind: chart
  x: {parameter: delta, start: 0.02, stop: 5.0, num: 250}
  y: {parameter: eps, start: -0.95, stop: 0.95, num: 96}
  accuracy: 1.0e-7
