"""The compiled kernels on systems of any size: every buffer they write lives through the
call (issue 23, item 1). Before the fix a workspace was a temporary freed before the C
call wrote into it: from n = 7 the process died (segmentation fault, heap corruption).

References: DOP853 (scipy) on the matrix equation X' = P(t) X, and numpy for the
screening kernels.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from enginemount import floquet
from enginemount.monodromy.driver import floquet_many
from enginemount.native.floquet_kernels import (
    mass_screen_kernel,
    peaks_kernel,
    segments_kernel,
    trace_kernel,
)
from fixtures import chain, dop853_monodromy

SIZES = [1, 2, 6, 7, 8, 12, 30, 60]


def _kernels_expected() -> bool:
    return shutil.which("gcc") is not None


def test_compiled_kernels_are_on_where_a_compiler_is():
    if not _kernels_expected():
        pytest.skip("no C compiler: the numpy path runs")
    assert segments_kernel() is not None


@pytest.mark.parametrize("n", SIZES)
def test_floquet_on_chains_against_dop853(n):
    system, K0, K1 = chain(n)
    r = floquet(system, accuracy=1e-9)
    ref = dop853_monodromy(n, K0, K1, 0.3)
    scale = max(1.0, float(np.abs(ref).max()))
    # DOP853 at rtol 1e-12 over ~2e2 steps: its own error is of order 1e-12
    assert np.abs(r.monodromy - ref).max() <= 1e-9 * scale
    assert r.instability_factor == pytest.approx(
        float(np.abs(np.linalg.eigvals(ref)).max()), abs=1e-9)
    assert r.converged


@pytest.mark.parametrize("n", [2, 7, 60])
def test_floquet_many_on_chains_against_dop853(n):
    eps = [0.1, 0.3, 0.5]
    built = [chain(n, e) for e in eps]
    results = floquet_many([b[0] for b in built], accuracy=1e-9)
    for (system, K0, K1), e, r in zip(built, eps, results, strict=True):
        ref = dop853_monodromy(n, K0, K1, e)
        assert np.abs(r.monodromy - ref).max() <= 1e-9 * max(1.0, float(np.abs(ref).max()))
        # each point is its own: the same as a call of floquet on it alone
        alone = floquet(system, accuracy=1e-9)
        assert np.abs(alone.monodromy - r.monodromy).max() <= 1e-12 * max(
            1.0, float(np.abs(ref).max()))


@pytest.mark.parametrize("n", [1, 7, 20])
def test_screening_kernels_at_any_size(n):
    """The peaks, mass-screen and trace kernels on rows of width 3 n^2 + n, against numpy."""
    if not _kernels_expected():
        pytest.skip("no C compiler")
    rng = np.random.default_rng(n)
    rows, width = 9, 3 * n * n + n
    C = np.zeros((rows, width))
    for r in range(rows):
        A = rng.standard_normal((n, n))
        M = A @ A.T + n * np.eye(n)
        D = rng.standard_normal((n, n))
        C[r, : n * n] = M.ravel()
        C[r, n * n: 2 * n * n] = D.ravel()
        C[r, 2 * n * n:] = rng.standard_normal(n * n + n)
    peaks = peaks_kernel()(C, np.array([4, 5]), width)
    assert np.array_equal(peaks, np.vstack([np.abs(C[:4]).max(0), np.abs(C[4:]).max(0)]))
    assert mass_screen_kernel()(C, n)
    traces, bad = trace_kernel()(C, n)
    expected = [np.trace(np.linalg.solve(C[r, : n * n].reshape(n, n),
                                         C[r, n * n: 2 * n * n].reshape(n, n)))
                for r in range(rows)]
    assert bad == 0
    np.testing.assert_allclose(traces, expected, rtol=1e-10, atol=1e-12)
