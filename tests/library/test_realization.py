"""tf2ss and minreal without slycot: against SLICOT (TD04AD through python-control) and known orders."""

import control
import numpy as np
import pytest

import lmirobust as lr


def _response(G, points):
    return np.array([np.asarray(G(z)).reshape(G.noutputs, G.ninputs) for z in points])


def _random_tf(rng, p, m, dt, shared):
    """A proper p×m transfer function; with ``shared`` every entry of a column has the same denominator."""
    num, den = [], []
    col_dens = [np.poly(rng.uniform(-0.9, 0.9, rng.integers(1, 3))) for _ in range(m)]
    for _ in range(p):
        row_num, row_den = [], []
        for j in range(m):
            d = col_dens[j] if shared else np.poly(rng.uniform(-0.9, 0.9, rng.integers(1, 3)))
            row_den.append(d)
            row_num.append(rng.standard_normal(len(d)))
        num.append(row_num)
        den.append(row_den)
    return control.tf(num, den, dt)


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("shared", [False, True])
def test_tf2ss_matches_slicot_td04ad(seed, shared):
    pytest.importorskip("slycot")
    rng = np.random.default_rng(seed)
    p, m = int(rng.integers(1, 4)), int(rng.integers(2, 4))
    G = _random_tf(rng, p, m, 0.1, shared)
    ours, slicot = lr.tf2ss(G), control.ss(G)          # python-control realizes a MIMO tf by TD04AD
    assert ours.nstates == slicot.nstates
    points = np.exp(1j * np.linspace(0.05, 3.0, 9)) * 1.01
    np.testing.assert_allclose(_response(ours, points), _response(slicot, points), rtol=1e-9, atol=1e-11)
    assert ours.dt == 0.1


def test_known_orders():
    rank_one = control.tf([[[1.0], [2.0]], [[2.0], [4.0]]], [[[1, 1], [1, 1]], [[1, 1], [1, 1]]])
    rank_two = control.tf([[[1.0], [2.0]], [[3.0], [4.0]]], [[[1, 1], [1, 1]], [[1, 1], [1, 1]]])
    row = control.tf([[[1.0], [1.0]]], [[[1, 1], [1, 2]]])
    static = control.tf([[[2.0], [0.0]], [[0.0], [3.0]]], [[[1.0], [1.0]], [[1.0], [1.0]]])
    assert [lr.tf2ss(G).nstates for G in (rank_one, rank_two, row, static)] == [1, 2, 2, 0]
    np.testing.assert_allclose(lr.tf2ss(static).D, [[2.0, 0.0], [0.0, 3.0]])


@pytest.mark.parametrize("seed", range(20))
def test_minreal_removes_hidden_modes_in_ill_conditioned_coordinates(seed):
    """A minimal part ⊕ an uncontrollable ⊕ an unobservable mode, mixed by state units over three decades and a rotation."""
    rng = np.random.default_rng(100 + seed)
    n, m, p = 4, 2, 2
    A0 = rng.standard_normal((n, n))
    A0 *= 0.9 / max(abs(np.linalg.eigvals(A0)))
    B0, C0, D = rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))
    A = np.zeros((n + 2, n + 2))
    A[:n, :n], A[n, n], A[n + 1, n + 1] = A0, 0.3, -0.6
    A[:n, n] = rng.standard_normal(n)          # the uncontrollable mode drives the minimal part
    A[n + 1, :n] = rng.standard_normal(n)      # the unobservable mode is driven by it
    B = np.vstack([B0, np.zeros((1, m)), rng.standard_normal((1, m))])
    C = np.hstack([C0, rng.standard_normal((p, 1)), np.zeros((p, 1))])
    # T = (state units 2^0 … 2^10, exact in floating point) · (a rotation), whose inverse is known to rounding.
    # (With a general T of condition 1e6, inv(T) is off by 1e-10 and the hidden modes become reachable at
    # 1e-5, beyond any default rank threshold: SLICOT's TB01PD keeps them too.  Units spread over 2^14 and more
    # need a tol given by the user on some seeds.)
    Qo, _ = np.linalg.qr(rng.standard_normal((n + 2, n + 2)))
    units = 2.0 ** rng.permutation(np.linspace(0, 10, n + 2).round())
    T, Ti = units[:, None] * Qo, Qo.T / units[None, :]
    full = control.ss(Ti @ A @ T, Ti @ B, C @ T, D, 1.0)
    G = lr.minreal(full)
    assert G.nstates == n
    points = np.exp(1j * np.linspace(0.1, 3.0, 7))
    exact = _response(control.ss(A0, B0, C0, D, 1.0), points)
    # the transformed data carry a rounding error of about cond(T)·eps; the reduction adds nothing beyond it
    carried = np.max(np.abs(_response(full, points) - exact))
    assert np.max(np.abs(_response(G, points) - exact)) <= 10 * carried + 1e-12 * np.max(np.abs(exact))
