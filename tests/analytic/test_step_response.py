"""The exact step response of linear phases (springnet.solver.linear.step_response)."""
import numpy as np
import pytest
from scipy.linalg import expm

from springnet.solver.linear import step_response


def reference(A, b, y0, tau):
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, b
    return np.array([(expm(M * t)[:n, :n] @ y0 + expm(M * t)[:n, n]) for t in tau]).T


@pytest.mark.parametrize("slow_rate", [0.0, -3.5e-10, 3.5e-10, -1e-3])
def test_flow_mode_next_to_fast_modes(slow_rate):
    """A rate that is zero up to round-off (a flow mode) beside fast ones: the response at small t
    must not be the difference of two huge numbers."""
    A = np.array([[slow_rate, 1e-10, 0.0], [0.0, -1e5, 2e4], [0.0, 3e4, -7e11]])
    b = np.array([1.3e-3, 2.0e-4, -5.0e-2])
    y0 = np.array([1e-9, -2e-9, 3e-12])
    tau = np.array([0.0, 1e-12, 1e-9, 1e-6, 1e-3])
    got = step_response(A, b, y0, tau)
    want = reference(A, b, y0, tau)
    np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-20)
    np.testing.assert_array_equal(got[:, 0], y0)
