"""Uncertain parameters, LFT models, the robust-stability margin and the worst-case gain (issue 17)."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.riccati.norms import hinf_norm_pencil
from lmirobust.uncertain import affine, block


def _response(sys, theta):
    return np.asarray(sys(np.exp(1j * theta)))


def test_ureal_interval_and_validation():
    k = lr.ureal("K", 2.0, percent=10)
    assert k.range == pytest.approx((1.8, 2.2)) and k.normalized(2.2) == pytest.approx(1.0)
    assert lr.ureal("T", 5.0, plusminus=0.5).half_width == 0.5
    with pytest.raises(lr.InvalidOptionError, match="exactly one"):
        lr.ureal("x", 1.0)
    with pytest.raises(lr.InvalidOptionError, match="positive width"):
        lr.ureal("x", 0.0, percent=10)
    with pytest.raises(lr.InvalidOptionError, match="two different parameters"):
        lr.ureal("x", 1.0, plusminus=1) + lr.ureal("x", 2.0, plusminus=1)


def test_rational_lft_samples_equal_the_direct_model(rng):
    w, z, k = lr.ureal("w0", 5.0, plusminus=1.0), lr.ureal("zeta", 0.3, plusminus=0.1), lr.ureal("K", 1.0, percent=20)
    T = lr.ureal("T1", 5.0, plusminus=0.3)
    A = block([[0.0, 1.0, 0.0], [-(w * w), -2 * z * w, 1.0], [0.0, 0.0, -1 / T]])
    G = lr.uss(A, [[0.0], [0.0], [k / T]], block([[w * w, 0.0, 0.0]]), 0.0).c2d(0.1)
    for _ in range(5):
        values = {"w0": rng.uniform(4, 6), "zeta": rng.uniform(0.2, 0.4), "K": rng.uniform(0.8, 1.2),
                  "T1": rng.uniform(4.7, 5.3)}
        direct = control.ss([[0, 1, 0], [-values["w0"] ** 2, -2 * values["zeta"] * values["w0"], 1],
                             [0, 0, -1 / values["T1"]]], [[0], [0], [values["K"] / values["T1"]]],
                            [[values["w0"] ** 2, 0, 0]], [[0]])
        direct = control.sample_system(direct, 0.1, method="bilinear")
        sampled = G.sample(values)
        for theta in (0.0, 0.3, 1.7, np.pi):
            assert abs(_response(sampled, theta) - _response(direct, theta)).max() < 1e-10
    assert set(G.repetitions) == {"w0", "zeta", "K", "T1"} and G.blocks.shape == (4, 2)


def test_affine_construction_repeats_each_parameter_its_rank(rng):
    p, q = lr.ureal("p", 1.0, plusminus=0.5), lr.ureal("q", -2.0, percent=30)
    X1 = np.outer(rng.standard_normal(4), rng.standard_normal(3))                  # rank 1
    X2 = rng.standard_normal((4, 2)) @ rng.standard_normal((2, 3))                 # rank 2
    X0 = rng.standard_normal((4, 3))
    X = affine(X0, {p: X1, q: X2})
    assert X.repetitions == {"p": 1, "q": 2}
    for pv, qv in ((1.3, -2.4), (0.5, -1.4), (1.0, -2.0)):
        assert np.allclose(X.evaluate({"p": pv, "q": qv}), X0 + (pv - 1.0) * X1 + (qv + 2.0) * X2, atol=1e-12)
    K = rng.standard_normal((3, 1)) @ rng.standard_normal((1, 3))
    assert (p * K).repetitions == {"p": 1}                                        # rank of K, not its size
    assert np.allclose((p * K).evaluate({"p": 1.4}), 1.4 * K)
    inverse = (p * np.eye(2) + np.diag([1.0, 2.0])).inv()
    assert np.allclose(inverse.evaluate({"p": 0.7}), np.linalg.inv(0.7 * np.eye(2) + np.diag([1.0, 2.0])))


def test_discretisation_is_bilinear_and_exact_or_refused():
    a = lr.ureal("a", -1.0, percent=50)
    G = lr.uss(a, 1.0, 1.0, 0.0)
    with pytest.raises(lr.UnsupportedError, match="bilinear"):
        G.c2d(0.1, method="zoh")
    Gd = G.c2d(0.1)
    exact = control.sample_system(control.ss([[-1.3]], [[1]], [[1]], [[0]]), 0.1, method="bilinear")
    assert abs(_response(Gd.sample({"a": -1.3}), 0.4) - _response(exact, 0.4)).max() < 1e-12


def _family(rng, n, k):
    A0 = rng.standard_normal((n, n))
    A0 -= (np.linalg.eigvals(A0).real.max() + rng.uniform(0.3, 1.5)) * np.eye(n)
    params = [lr.ureal(f"p{i}", 1.0, plusminus=rng.uniform(0.2, 1.0)) for i in range(k)]
    terms = {p: np.outer(rng.standard_normal(n), rng.standard_normal(n)) * rng.uniform(0.3, 1.5) for p in params}
    return A0, params, terms


def _brute_force_margin(A0, params, terms, alpha_max, n_grid=9, n_alpha=500):
    """The smallest box scaling at which some point of a dense grid of the box surface has a pole with Re ≥ 0.

    Continuous-time eigenvalues of A(δ) = A0 + Σ δᵢhᵢXᵢ: the bilinear map keeps the stability
    boundary, so this is the discrete margin too.
    """
    k = len(params)
    pts = np.linspace(-1, 1, n_grid)
    steps = [terms[p] * p.half_width for p in params]
    alphas = np.linspace(0, alpha_max, n_alpha)[1:]
    best = np.inf
    rest = np.array(np.meshgrid(*[pts] * (k - 1))).reshape(k - 1, -1).T if k > 1 else [np.zeros(0)]
    for face in range(k):
        for sign in (-1.0, 1.0):
            for r in rest:
                d = np.insert(r, face, sign)
                step = sum(di * Xi for di, Xi in zip(d, steps))
                unstable = np.linalg.eigvals(A0[None] + alphas[:, None, None] * step[None]).real.max(axis=1) >= 0
                if unstable.any():
                    j = int(np.argmax(unstable))
                    lo, hi = (alphas[j - 1] if j else 0.0), alphas[j]
                    for _ in range(50):
                        mid = 0.5 * (lo + hi)
                        lo, hi = (lo, mid) if np.linalg.eigvals(A0 + mid * step).real.max() >= 0 else (mid, hi)
                    best = min(best, hi)
    return best


@pytest.mark.parametrize("cover", ["lft", "perturbation"])
def test_stability_margin_against_a_dense_grid_of_the_box(cover):
    rng = np.random.default_rng(4)
    for _ in range(10):
        n, k = int(rng.integers(2, 4)), int(rng.integers(1, 4))
        A0, params, terms = _family(rng, n, k)
        loop = lr.uss(affine(A0, terms), rng.standard_normal((n, 1)), rng.standard_normal((1, n)), 0.0).c2d(0.1)
        result = lr.robust_stability(loop, cover=cover)
        assert result.certificate["cover"] == cover
        grid = _brute_force_margin(A0, params, terms, 3 * result.margin_upper)
        assert result.margin <= grid * (1 + 1e-9)                     # certified: never above what the grid finds
        assert result.margin_upper <= grid * (1 + 1e-6)                # a destabilising point at least as small
        assert result.margin_upper >= grid * (1 - 0.05)
        assert result.margin >= result.margin_upper / 1.05 ** (1 if cover == "lft" else 2) and result.verified
        assert "verified" in result.summary()


def test_perturbation_cover_bounds_the_loop_on_every_arc(rng):
    """‖M₁₁(z) − P‖ ≤ f at random points of each arc, M₁₁ the *original* realization (truncation included)."""
    from lmirobust.uncertain.perturbation_cover import _arc_pieces, _balanced_m11

    n = 8
    T = np.linalg.qr(rng.standard_normal((n, n)))[0] @ np.diag(np.logspace(0, 4, n))       # condition 1e4
    modes = np.diag([0.0, 0.0, 0.995, -0.5, 0.3, 0.0, 0.6, 0.2])
    modes[:2, :2] = [[0.97, 0.2], [-0.2, 0.97]]                                            # a lightly damped pair
    A = T @ modes @ np.linalg.inv(T)
    assert np.abs(np.linalg.eigvals(A)).max() < 1
    B, C, D = rng.standard_normal((n, 2)), rng.standard_normal((2, n)), rng.standard_normal((2, 2))
    Ar, Br, Cr, Dr, eps = _balanced_m11(A, B, C, D, 1.0, rel_tail=1e-3)
    assert Ar.shape[0] < n and eps > 0                                  # something was truncated
    checked = 0
    for width in (1e-3, 1e-2, 0.1, 0.5):
        for a in rng.uniform(0, np.pi - width, 6):
            P, f = _arc_pieces(Ar, Br, Cr, Dr, eps, a, a + width)
            if P is None:
                continue
            for theta in rng.uniform(a, a + width, 8):
                z = np.exp(1j * theta)
                Mz = D + C @ np.linalg.solve(z * np.eye(n) - A, B)
                assert np.linalg.norm(Mz - P, 2) <= f * (1 + 1e-9)
                checked += 1
    assert checked > 100


def test_margin_of_a_first_order_loop_by_hand():
    # closed-loop pole a − k: nominal −1.5, unstable at box scaling 1.5 (a = −0.5 + 0.5α, k = 1 − 0.5α)
    a, k = lr.ureal("a", -0.5, plusminus=0.5), lr.ureal("k", 1.0, percent=50)
    loop = lr.uss(a - k, 1.0, 1.0, 0.0).c2d(0.1)
    result = lr.robust_stability(loop)
    assert result.margin_upper == pytest.approx(1.5, rel=1e-9) and result.frequency == pytest.approx(0.0, abs=1e-9)
    assert result.worst_parameters == pytest.approx({"a": 0.25, "k": 0.25}) and result.verified
    assert 1.5 / 1.05 <= result.margin < 1.5
    with pytest.raises(lr.AssumptionError, match="discretise"):
        lr.robust_stability(lr.uss(a - k, 1.0, 1.0, 0.0))


def test_worst_case_gain_brackets_a_grid_of_the_box():
    rng = np.random.default_rng(7)
    for _ in range(3):
        n, k = int(rng.integers(2, 4)), int(rng.integers(1, 3))
        A0, params, terms = _family(rng, n, k)
        for p in params:
            terms[p] *= 0.2
        loop = lr.uss(affine(A0, terms), rng.standard_normal((n, 1)), rng.standard_normal((1, n)), 0.0).c2d(0.1)
        result = lr.worst_case_gain(loop)
        names = [p.name for p in params]
        grid = max(hinf_norm_pencil(loop.sample(normalized=dict(zip(names, pt)))).value
                   for pt in np.array(np.meshgrid(*[np.linspace(-1, 1, 7)] * k)).reshape(k, -1).T)
        assert result.verified and result.lower >= grid * (1 - 1e-9) and grid <= result.upper
        assert result.upper <= result.lower * 1.05


def _transformed(loop, T, S):
    """The same uncertain loop in state coordinates T and with the Δ channels scaled by S (commuting with Δ)."""
    M = loop.M
    n = loop.n_channels
    Ti = np.linalg.inv(T)
    L = np.eye(M.noutputs)
    R = np.eye(M.ninputs)
    L[:n, :n], R[:n, :n] = S, np.linalg.inv(S)
    M2 = control.ss(Ti @ M.A @ T, Ti @ M.B @ R, L @ M.C @ T, L @ M.D @ R, M.dt)
    return lr.UncertainSystem(M2, loop.channels)


def test_margin_and_worst_case_gain_are_invariant_under_coordinates_and_channel_scalings():
    rng = np.random.default_rng(11)
    A0, params, terms = _family(rng, 3, 2)
    for p in params:
        terms[p] *= 0.3
    loop = lr.uss(affine(A0, terms), rng.standard_normal((3, 1)), rng.standard_normal((1, 3)), 0.0).c2d(0.1)
    base, gain = lr.robust_stability(loop), lr.worst_case_gain(loop)
    for _ in range(2):
        U, _, Vh = np.linalg.svd(rng.standard_normal((3, 3)))
        T = U @ np.diag(np.logspace(0, 3, 3)) @ Vh                                  # condition 1e3
        reps = list(loop.repetitions.values())
        S = np.diag(np.repeat(10 ** rng.uniform(-2, 2, len(reps)), reps))         # commutes with Δ
        other = _transformed(loop, T, S)
        again = lr.robust_stability(other)
        assert again.margin_upper == pytest.approx(base.margin_upper, rel=1e-7) and again.verified
        assert base.margin_upper / 1.05 <= again.margin <= again.margin_upper
        g = lr.worst_case_gain(other)
        assert g.lower == pytest.approx(gain.lower, rel=1e-7) and g.upper <= g.lower * 1.05


def test_perturbation_cover_margin_is_invariant_under_coordinates_and_channel_scalings():
    """The cover balances M₁₁ itself, so coordinates of condition 1e4 and channel scalings over 1e4 change nothing."""
    rng = np.random.default_rng(11)                       # the loop of the test above
    A0, params, terms = _family(rng, 3, 2)
    for p in params:
        terms[p] *= 0.3
    loop = lr.uss(affine(A0, terms), rng.standard_normal((3, 1)), rng.standard_normal((1, 3)), 0.0).c2d(0.1)
    base = lr.robust_stability(loop, cover="perturbation")
    for _ in range(2):
        U, _, Vh = np.linalg.svd(rng.standard_normal((3, 3)))
        T = U @ np.diag(np.logspace(0, 4, 3)) @ Vh
        reps = list(loop.repetitions.values())
        S = np.diag(np.repeat(10 ** rng.uniform(-2, 2, len(reps)), reps))
        again = lr.robust_stability(_transformed(loop, T, S), cover="perturbation")
        assert again.margin_upper == pytest.approx(base.margin_upper, rel=1e-7) and again.verified
        assert again.margin == pytest.approx(base.margin, rel=1e-9)          # the same certified level


def test_a_double_pole_meeting_at_z_1_is_verified_by_its_crossing():
    # A(δ) = [[c, 1], [d, c]], c = 1 + α(δ − δ*), d = β(δ − δ*): poles c ± √d, a complex pair inside the
    # circle for δ < δ* (∣z∣² = 1 − (2α − β)h + α²h², h = δ* − δ) that meets at z = 1 for δ = δ* and splits
    # on the real axis beyond; α = β = 0.5 keep the pair inside for h < 2, so δ = −1 is stable and δ* = 0.5 is the
    # only crossing in the box.  Near δ* the poles move like √(β∣δ − δ*∣): a δ* off by 1e-10 puts them 5e-6 off
    # the circle, which the pole test alone would not verify; the crossing test does.
    from lmirobust.uncertain.robust import _destabilising_pole

    alpha, beta, star = 0.5, 0.5, 0.5
    delta = lr.ureal("delta", 0.0, plusminus=1.0)
    c = 1.0 + alpha * (delta - star)
    loop = lr.uss(block([[c, 1.0], [beta * (delta - star), c]]), [[0.0], [1.0]], [[1.0, 0.0]], 0.0, dt=0.1)
    result = lr.robust_stability(loop)
    assert result.margin_upper == pytest.approx(star, rel=1e-8) and result.verified
    assert result.worst_parameters["delta"] == pytest.approx(star, rel=1e-8)
    off = {"delta": star * (1 + 1e-10)}
    pole, verified = _destabilising_pole(loop, off)
    assert abs(abs(pole) - 1) > 1e-6 and verified                    # found by the crossing, not the pole
    assert not _destabilising_pole(loop, {"delta": 0.9 * star})[1]    # a stable point is not verified
