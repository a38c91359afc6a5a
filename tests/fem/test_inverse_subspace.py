"""Inverse subspace iteration (`eigen.inverse_subspace`) on a small dense pencil: the eigenvalues nearest zero to
its tolerance, also when it stops on the extrapolated change."""

import numpy as np
import pytest

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")
pytestmark = pytest.mark.fem

from reproduction.fem.axisymmetric.eigen import inverse_subspace  # noqa: E402


def _pencil(n=60, seed=3):
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    values = np.concatenate([[-0.31, 0.047, 0.9, 1.7], np.linspace(3.0, 40.0, n - 4)])
    K = Q @ np.diag(values) @ Q.T
    M = np.diag(rng.uniform(0.5, 2.0, n))
    return K, M


@pytest.mark.parametrize("tol", [1e-8, 1e-5])
def test_the_values_nearest_zero_to_the_tolerance(tol):
    K, M = _pencil()
    exact = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    near = exact[np.argsort(np.abs(exact))[:2]]
    rng = np.random.default_rng(0)
    V = rng.standard_normal((K.shape[0], 4))  # a poor start: several iterations
    out = inverse_subspace(V, lambda Y: M @ Y, lambda Y: Y.T @ K @ Y, lambda B: np.linalg.solve(K, B), lambda Y: Y,
                           lambda A, B: A.T @ B, track=2, tol=tol, max_iterations=40)
    assert out.converged and out.iterations >= 3
    got = np.sort(out.values[np.argsort(np.abs(out.values))[:2]])
    assert np.allclose(got, np.sort(near), rtol=0, atol=10 * tol * np.maximum(np.abs(np.sort(near)), 1e-2))


def _run(K, M, V, rayleigh=None, **options):
    return inverse_subspace(V, lambda Y: M @ Y, rayleigh or (lambda Y: Y.T @ K @ Y), lambda B: np.linalg.solve(K, B),
                            lambda Y: Y, lambda A, B: A.T @ B, **options)


def test_the_lowest_values_are_converged_too_when_they_are_not_the_nearest_zero():
    """After a fold the lowest value (read as eig0) is negative and farther from zero than the next two: it is
    converged to the tolerance as well, although it converges slowest."""
    rng = np.random.default_rng(5)
    n = 60
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    values = np.concatenate([[-2.6, 0.8, 1.1, 2.9], np.linspace(3.0, 40.0, n - 4)])
    K, M = Q @ np.diag(values) @ Q.T, np.eye(n)
    out = _run(K, M, rng.standard_normal((n, 4)), track=2, tol=1e-10, max_iterations=200)
    assert out.converged
    assert np.allclose(np.sort(out.values)[:2], [-2.6, 0.8], rtol=0, atol=1e-8)


def test_values_at_the_rounding_floor_are_accepted_there_and_only_with_its_bound():
    """A Rayleigh quotient with noise of 1e-9 (the rounding of a stiff K) never settles to tol = 1e-12: without a
    rounding bound the iteration does not converge; with a bound of 1e-8 it stops once the change no longer
    falls, the values within the noise."""
    K, M = _pencil()
    exact = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    noise = np.random.default_rng(7)

    def noisy(Y):
        E = 1e-9 * noise.standard_normal((Y.shape[1], Y.shape[1]))
        return Y.T @ K @ Y + (E + E.T) / 2

    V = np.random.default_rng(0).standard_normal((K.shape[0], 4))
    options = dict(track=2, tol=1e-12, max_iterations=40)
    assert not _run(K, M, V, noisy, **options).converged
    out = _run(K, M, V, noisy, rounding=lambda Z: np.full(Z.shape[1], 1e-8), **options)
    assert out.converged and out.iterations < 40
    near = exact[np.argsort(np.abs(exact))[:2]]
    got = out.values[np.argsort(np.abs(out.values))[:2]]
    assert np.allclose(np.sort(got), np.sort(near), rtol=0, atol=1e-7)
