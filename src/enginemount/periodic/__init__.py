"""Linear systems with time-periodic coefficients, the one type every analysis
consumes: ``system`` (:class:`~enginemount.periodic.system.PeriodicSystem`), ``sampling``
(coefficients at many times), ``coefficients`` (sampled matrices, state form), ``checks``
(singular or non-finite mass) and ``structure`` (uncoupled DOF groups)."""
