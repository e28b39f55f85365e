"""Stability over speed: sweeps of the instability factor and the refinement of their
unstable intervals tongue by tongue (the Campbell branches, the resonance searches, the
rounds of Floquet points on the run's executor). Below the analysis kinds, above the
Floquet engine and the execution stage."""
