"""From a periodic system to its Floquet multipliers.

``driver`` (:func:`~enginemount.monodromy.driver.floquet`,
:func:`~enginemount.monodromy.driver.floquet_many`) runs the step ladder of ``ladder``
with an integrator of ``integrators`` (chosen by name), takes the spectra of ``spectra``
and returns a ``result``. This package module imports nothing: import from the
submodules.
"""
