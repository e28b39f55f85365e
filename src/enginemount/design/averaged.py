"""The time-averaged (LTI) coefficients inside the NLP: ``M_bar, D_bar, K_bar`` of the
design and the speed as CasADi symbols, for the LTI model
(:class:`~enginemount.design.monodromy.AveragedMonodromy`, ``constant`` responses) and the
speed-independent rows (:mod:`enginemount.design.constraints`)."""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.models.averaged import AVERAGE_SAMPLES

__all__ = ["averaged_matrices"]


def averaged_matrices(coefficients: ca.Function, p: ca.MX, f, samples: int = AVERAGE_SAMPLES):
    """``(M_bar, D_bar, K_bar)``: the coefficients averaged over ``samples`` uniform
    points of one revolution at speed ``f`` (the CasADi graph of
    :func:`~enginemount.models.averaged.mean_coefficients`, with its sample count): the
    constant (LTI) model."""
    n = coefficients.size1_out(0)
    t = ca.DM(np.arange(samples) / samples).T / f
    Mv, Dv, Kv, _ = coefficients.map(samples)(t, ca.repmat(p, 1, samples))
    return tuple(sum(V[:, k * n:(k + 1) * n] for k in range(samples)) / samples
                 for V in (Mv, Dv, Kv))
