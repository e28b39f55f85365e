# Paper, Figure 6: regions of instability of the SDOF rotor-mount equation (eq 29),
#   (1 - eps sin^2 g) q'' - 3/2 eps sin(2g) q' + delta q = 0,  period pi in g = omega t,
# in the (delta, eps) plane. The paper gives no axis ranges in the text; these are ours.
name: figure6
description: Stability chart of the SDOF rotor-mount equation eq 29 (paper Figure 6)
formulation: paper
sdof: {delta: 1.0, eps: 0.0}       # base values; both axes are charted
analysis:
  kind: chart
  x: {parameter: delta, start: 0.02, stop: 5.0, num: 250}
  y: {parameter: eps, start: -0.95, stop: 0.95, num: 96}
  accuracy: 1.0e-7
