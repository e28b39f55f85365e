"""Forced response: the periodic steady state of any forced periodic system
(``periodic``, by collocation or shooting, on the bases of ``collocation``), the forces
the mounts transmit (``transmitted``), an engine model's response at a speed and the
time-varying against constant comparison (``forced``), and static load cases
(``static``, the one place where static loads are assembled)."""
