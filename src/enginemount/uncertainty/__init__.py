"""Uncertainty: designs under their tolerances. The sample design on scrambled Sobol'
points (:mod:`~.sampling`), what one chunk of samples computes (:mod:`~.outputs`), the
statistics of a Monte Carlo with its Sobol' indices (:mod:`~.statistics`), and the exact
derivatives of the outputs with respect to the parameters (:mod:`~.derivatives`,
:mod:`~.monodromy_derivative`). Below the analysis kinds (``robustness``,
``sensitivity``); above the execution stage, the Floquet engine, the responses and the
design's differentiable graphs."""
