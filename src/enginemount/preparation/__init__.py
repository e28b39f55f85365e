"""Preparation of a run below the analysis kinds: the model a problem describes at its
operating point (:mod:`~enginemount.preparation.model`) and the plausibility checks of
the problem and its model (warnings: speeds, isolation, gas tables, mount loads and
travel; the torque-roll axis and the elastic centre)."""
