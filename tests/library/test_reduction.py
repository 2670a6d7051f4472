"""Model reduction: Hammarling factors, Hankel values, SPA/truncation against SLICOT, bounds, non-minimal, unstable."""

import control
import numpy as np
import pytest
import scipy.linalg as sla

import lmirobust as lr
from lmirobust.gramians import stein_cholesky
from lmirobust.ncf import normalized_lcf
from conftest import random_stable


def test_hammarling_factor_solves_the_stein_equation(rng):
    for n, p in [(1, 1), (5, 2), (17, 3), (30, 1)]:
        G = random_stable(rng, n, 1, p, radius=(0.5, 0.99))
        A, C = np.asarray(G.A), np.asarray(G.C)
        R = stein_cholesky(A, C)
        W = sla.solve_discrete_lyapunov(A.T, C.T @ C)
        assert np.allclose(np.tril(R, -1), 0)
        assert np.linalg.norm(R.T @ R - W) <= 1e-11 * np.linalg.norm(W)


def test_hankel_values_equal_slycot(rng):
    slycot = pytest.importorskip("slycot")
    for n in (3, 10, 25):
        G = random_stable(rng, n, 2, 3)
        ours = lr.hankel_singular_values(G)
        theirs = slycot.ab09ad("D", "B", "N", n, 2, 3, G.A.copy(), G.B.copy(), G.C.copy(), nr=n)[-1]
        assert np.allclose(ours, theirs, rtol=1e-8)


def _response_gap(G1, G2):
    return max(np.abs(G1(np.exp(1j * t)) - G2(np.exp(1j * t))).max() for t in np.linspace(0, np.pi, 25))


_AB09BD_SCRIPT = """
import os, sys, numpy as np, slycot
d = {k: np.array(v, dtype=float, order="F") for k, v in np.load(sys.argv[1]).items()}
out = slycot.ab09bd("D", "N", "N", d["A"].shape[0], d["B"].shape[1], d["C"].shape[0], d["A"], d["B"], d["C"], d["D"],
                    nr=int(d["nr"]))
np.savez(sys.argv[2], A=out[1], B=out[2], C=out[3], D=out[4])
sys.stdout.flush()
os._exit(0)                      # before the corrupted heap is freed
"""


def _ab09bd_in_subprocess(G, nr, tmp_path):
    """SLICOT AB09BD (balancing-free SPA) in a child process.

    In slycot 0.7.1, job="N" corrupts the heap of the calling process (a later, unrelated LAPACK call
    aborts), and job="B" returns, on the system of the test below, a model whose error (4.5e-4) exceeds
    the a-priori bound 2Σσ_tail (1.7e-4); so the oracle runs isolated, with job="N".
    """
    import subprocess
    import sys

    src, dst = tmp_path / "in.npz", tmp_path / "out.npz"
    np.savez(src, A=np.asarray(G.A), B=np.asarray(G.B), C=np.asarray(G.C), D=np.asarray(G.D), nr=nr)
    subprocess.run([sys.executable, "-c", _AB09BD_SCRIPT, str(src), str(dst)], check=True, timeout=120)
    out = np.load(dst)
    return control.ss(out["A"], out["B"], out["C"], out["D"], G.dt)


def test_truncation_and_spa_equal_slycot(rng, tmp_path):
    slycot = pytest.importorskip("slycot")
    G = random_stable(rng, 12, 2, 2)
    n = 12
    nr, Ar, Br, Cr, _ = slycot.ab09ad("D", "B", "N", n, 2, 2, G.A.copy(), G.B.copy(), G.C.copy(), nr=5)
    ref = control.ss(Ar, Br, Cr, G.D, G.dt)
    assert _response_gap(lr.balred(G, 5, method="truncate").reduced, ref) < 1e-8
    ref = _ab09bd_in_subprocess(G, 5, tmp_path)
    assert _response_gap(lr.balred(G, 5, method="spa").reduced, ref) < 1e-8


@pytest.mark.parametrize("seed", range(6))
def test_error_within_bound_and_dc_gain(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 41))
    G = random_stable(rng, n, 2, 2, radius=(0.3, 0.98))
    r = int(rng.integers(1, n))
    spa = lr.balred(G, r)
    rounding = 1e-12 * lr.hinf_norm(G).value        # errors at the level of the arithmetic
    assert spa.error <= spa.error_bound * (1 + 1e-8) + rounding
    assert np.allclose(control.dcgain(spa.reduced), control.dcgain(G), rtol=1e-10, atol=1e-10)
    bt = lr.balred(G, r, method="truncate")
    assert bt.error <= bt.error_bound * (1 + 1e-8) + rounding


def test_order_by_tolerance(rng):
    G = random_stable(rng, 15, 1, 1)
    res = lr.balred(G, tol=1e-3)
    assert res.error_bound <= 1e-3 and res.error <= 1e-3
    tails = 2 * np.cumsum(res.hsv[::-1])[::-1]
    r = res.reduced.nstates
    assert r == 0 or tails[r - 1] > 1e-3          # smallest such order


def test_order_by_relative_tolerance_is_the_absolute_one_at_rtol_sigma_1(rng):
    G = random_stable(rng, 15, 1, 1)
    rel = lr.balred(G, rtol=1e-4, method="truncate")
    absolute = lr.balred(G, tol=1e-4 * rel.hsv[0], method="truncate")
    assert rel.reduced.nstates == absolute.reduced.nstates and rel.error_bound == absolute.error_bound
    assert rel.error_bound <= 1e-4 * rel.hsv[0]
    with pytest.raises(lr.DimensionError, match="exactly one"):
        lr.balred(G, tol=1e-3, rtol=1e-4)
    with pytest.raises(lr.DimensionError, match="order=, tol= and rtol="):
        lr.balred(G, 3, rtol=1e-4)
    with pytest.raises(lr.InvalidOptionError, match="^rtol= chooses the order"):
        lr.balred(G, rtol=1e-4, output_weight=G)
    with pytest.raises(lr.InvalidOptionError, match="^tol= chooses the order"):
        lr.balred(G, tol=1e-4, output_weight=G)


def _nonminimal(rng):
    """A 4-state minimal system padded with near-cancelling and exactly uncontrollable modes (Table 6.1 style)."""
    G = random_stable(rng, 4, 1, 1, radius=(0.5, 0.9))
    A = sla.block_diag(G.A, np.diag([0.3, -0.2, 0.5, 0.1]), np.diag([0.7, 0.6]))
    B = np.vstack([G.B, 1e-12 * np.ones((4, 1)), np.zeros((2, 1))])
    C = np.hstack([G.C, 1e-13 * np.ones((1, 4)), np.ones((1, 2))])
    return G, control.ss(A, B, C, G.D, G.dt)


def test_nonminimal_system_reduces_where_plain_cholesky_fails(rng):
    G, big = _nonminimal(rng)
    Wc = sla.solve_discrete_lyapunov(big.A, big.B @ big.B.T)
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.cholesky(Wc)                     # the plain route breaks on the singular Gramian
    hsv = lr.hankel_singular_values(big)
    assert np.all(np.isfinite(hsv)) and hsv[-1] < 1e-20 and hsv[4] < 1e-20
    res = lr.balred(big, 4)
    assert res.reduced.nstates == 4 and np.all(np.isfinite(res.reduced.A))
    assert res.error < 1e-10 and _response_gap(res.reduced, G) < 1e-10


def test_unstable_is_refused_and_ncf_reduce_handles_it(rng):
    G = random_stable(rng, 8, 1, 1, radius=(1.05, 1.2))
    with pytest.raises(lr.AssumptionError, match="ncf_reduce"):
        lr.balred(G, 3)
    res = lr.ncf_reduce(G, 4)
    assert res.error <= res.error_bound * (1 + 1e-8)
    Nr, Mr = res.factors["N_r"], res.factors["M_r"]
    for t in np.linspace(0, np.pi, 30):          # N N* + M M* = I up to the reduction error
        z = np.exp(1j * t)
        F = np.hstack([np.atleast_2d(Nr(z)), np.atleast_2d(Mr(z))])
        assert abs(np.linalg.norm(F, 2) - 1) <= 2 * res.error_bound + 1e-9


def test_normalized_coprime_factors_are_normalized(rng):
    G = random_stable(rng, 6, 2, 2, radius=(1.1, 1.3))
    N, M, NM = normalized_lcf(G)[:3]
    assert lr.spectral_radius(NM.A) < 1
    for t in np.linspace(0, np.pi, 20):
        z = np.exp(1j * t)
        F = np.hstack([N(z), M(z)])
        assert np.allclose(F @ F.conj().T, np.eye(2), atol=1e-10)
        assert np.allclose(np.linalg.solve(M(z), N(z)), G(z), atol=1e-8)


def test_bad_orders(rng):
    G = random_stable(rng, 5, 1, 1)
    with pytest.raises(lr.DimensionError, match="order=7"):
        lr.balred(G, 7)
    with pytest.raises(lr.DimensionError, match="exactly one"):
        lr.balred(G)
    with pytest.raises(lr.InvalidOptionError):
        lr.balred(G, 2, method="magic")


# --- frequency-weighted balancing (Enns) -----------------------------------------------------------

def _dense_weighted_truncation(G, Wo, Wi, r):
    """Independent route: the weighted Gramians from dense Stein solves (scipy), balanced by eigenvectors."""
    A, B, C, D = G.A, G.B, G.C, G.D
    n = A.shape[0]
    Ao = np.block([[A, np.zeros((n, Wo.nstates))], [Wo.B @ C, Wo.A]])
    Co = np.hstack([Wo.D @ C, Wo.C])
    Ac = np.block([[A, B @ Wi.C], [np.zeros((Wi.nstates, n)), Wi.A]])
    Bc = np.vstack([B @ Wi.D, Wi.B])
    Xo = sla.solve_discrete_lyapunov(Ao.T, Co.T @ Co)[:n, :n]
    Xc = sla.solve_discrete_lyapunov(Ac, Bc @ Bc.T)[:n, :n]
    Lc = np.linalg.cholesky(Xc)
    lam, V = np.linalg.eigh(Lc.T @ Xo @ Lc)
    order = np.argsort(lam)[::-1]
    hsv, V = np.sqrt(lam[order]), V[:, order]
    T = Lc @ V / np.sqrt(hsv)[None, :]
    Ti = np.linalg.inv(T)
    Ab, Bb, Cb = Ti @ A @ T, Ti @ B, C @ T
    return hsv, control.ss(Ab[:r, :r], Bb[:r], Cb[:, :r], D, G.dt)


def test_weighted_balancing_equals_dense_gramians(rng):
    G, Wo, Wi = random_stable(rng, 8, 2, 2), random_stable(rng, 3, 2, 2), random_stable(rng, 2, 2, 2)
    hsv, ref = _dense_weighted_truncation(G, Wo, Wi, 4)
    res = lr.balred(G, 4, "truncate", output_weight=Wo, input_weight=Wi)
    assert np.allclose(res.hsv, hsv, rtol=1e-8)
    assert _response_gap(res.reduced, ref) < 1e-8
    assert res.method == "weighted-truncate" and res.error_bound == np.inf
    E = Wo * (G - res.reduced) * Wi
    assert res.weighted_error == pytest.approx(lr.hinf_norm(E).value, rel=1e-7)
    assert res.error == pytest.approx(lr.hinf_norm(G - res.reduced).value, rel=1e-7)


def test_identity_weights_are_the_unweighted_reduction(rng):
    G = random_stable(rng, 9, 2, 3)
    plain = lr.balred(G, 4)
    same = lr.balred(G, 4, output_weight=np.eye(3), input_weight=np.eye(2))
    assert np.allclose(same.hsv, plain.hsv, rtol=1e-10)
    assert _response_gap(same.reduced, plain.reduced) < 1e-10
    assert same.weighted_error == pytest.approx(plain.error, rel=1e-8)


def test_weighted_reduction_is_invariant_under_state_coordinates(rng):
    G, Wo = random_stable(rng, 8, 2, 2), random_stable(rng, 3, 2, 2)
    Q, _ = np.linalg.qr(rng.standard_normal((8, 8)))
    k = np.round(rng.uniform(0, 20, 8))                      # condition number up to 1e6, exact in binary
    T, Ti = Q * np.exp2(k)[None, :], np.exp2(-k)[:, None] * Q.T
    G2 = control.ss(Ti @ G.A @ T, Ti @ G.B, G.C @ T, G.D, G.dt)
    a, b = lr.balred(G, 3, output_weight=Wo), lr.balred(G2, 3, output_weight=Wo)
    assert np.allclose(b.hsv, a.hsv, rtol=1e-6, atol=1e-10 * a.hsv[0])
    assert b.weighted_error == pytest.approx(a.weighted_error, rel=1e-6)
    assert _response_gap(a.reduced, b.reduced) < 1e-7


def test_bad_weights(rng):
    G = random_stable(rng, 5, 2, 3)
    with pytest.raises(lr.InvalidOptionError, match="give order="):
        lr.balred(G, tol=1e-3, output_weight=np.eye(3))
    unstable = control.ss([[1.2]], [[1, 0, 0]], [[1], [0], [0]], np.zeros((3, 3)), G.dt)
    with pytest.raises(lr.AssumptionError, match="output_weight is not stable"):
        lr.balred(G, 2, output_weight=unstable)
    with pytest.raises(lr.DimensionError, match="output weight filters the outputs"):
        lr.balred(G, 2, output_weight=np.eye(2))
    with pytest.raises(lr.DimensionError, match="input weight drives the inputs"):
        lr.balred(G, 2, input_weight=np.eye(3))
    with pytest.raises(lr.TimebaseError):
        lr.balred(G, 2, input_weight=control.ss([[0.5]], [[1, 0]], [[1], [0]], np.eye(2), 0.37))


def _two_by_two_loop_shaping_controller():
    """An 8-state controller of a 2×2 loop-shaping design (PI-like weights, integrators at 1 − 1e-6)."""
    dt = 0.1
    Gc = control.tf([[[1.0], [0.5]], [[0.2], [1.0]]], [[[1, 1], [1, 2]], [[1, 1.5], [1, 0.8]]])
    w = control.ss(control.tf([0.5, -0.35], [1, -1 + 1e-6], dt))
    return lr.ncfsyn(lr.c2d(Gc, dt), control.append(w, w), method="riccati").controller


def test_ncf_reduce_refuses_an_order_whose_factors_mean_nothing():
    """A factor error ≥ 1 (here 1.31, with M_r nearly singular: a reduced D of 9e4) is refused, naming the
    lowest order whose a-priori bound is below 1; that order is accepted."""
    K = _two_by_two_loop_shaping_controller()
    assert K.nstates == 8
    with pytest.raises(lr.InvalidOptionError, match=r"order 1: the factor error .* order >= 2"):
        lr.ncf_reduce(K, 1)
    result = lr.ncf_reduce(K, 2)
    assert result.error < 1.0 and result.error <= result.error_bound * (1 + 1e-9)
    assert np.max(np.abs(result.reduced.D)) < 10 * np.max(np.abs(K.D)) + 1.0
