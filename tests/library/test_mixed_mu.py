"""Mixed μ (real and complex blocks) against closed forms, hand cases, and its own invariances (issue 17)."""

import warnings

import numpy as np
import pytest
import scipy.optimize

import lmirobust as lr
from lmirobust.blocks import as_structure


def _rank_one_problem(structure, rng):
    """``(a, b, M = a b^H)``: a random complex rank-one M of the structure's shape."""
    a = rng.standard_normal(structure.m_rows) + 1j * rng.standard_normal(structure.m_rows)
    b = rng.standard_normal(structure.m_cols) + 1j * rng.standard_normal(structure.m_cols)
    return a, b, np.outer(a, b.conj())


def _rank_one_mu(a, b, blocks):
    """μ(a bᴴ) = inf_x Σ_real |Re zᵢ + x Im zᵢ| + sqrt(1 + x²) Σ_complex |zᵢ| (zᵢ = bᵢᴴaᵢ, ‖aᵢ‖‖bᵢ‖ for full).

    det(I − abᴴΔ) = 1 − Σ bᵢᴴΔᵢaᵢ: the smallest ε with 1 in ε·(Σ_real [−1, 1]zᵢ + Σ_complex disc(|zᵢ|)),
    whose gauge is the infimum over directions u = (1, x) of the support function over ⟨u, 1⟩ = 1.
    """
    structure = as_structure(blocks)
    real, radius = [], 0.0
    for block, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
        ai, bi = a[rs], b[cs]
        if block.real:
            real.append(np.vdot(bi, ai))
        elif block.scalar:
            radius += abs(np.vdot(bi, ai))
        else:
            radius += np.linalg.norm(ai) * np.linalg.norm(bi)
    real = np.array(real)

    def support(x):
        return np.sum(np.abs(real.real + x * real.imag)) + np.sqrt(1 + x * x) * radius

    kinks = [-z.real / z.imag for z in real if z.imag != 0]
    candidates = [support(x) for x in kinks + [0.0]]
    local = scipy.optimize.minimize_scalar(support, bracket=(-1.0, 1.0))
    return min(candidates + [local.fun])


@pytest.mark.parametrize("blocks", [[[-1, 0], [-1, 0], [1, 1]], [[-2, 0], [1, 1]], [[-1, 0], [2, 2]],
                                    [[-1, 0], [-1, 0], [-1, 0]], [[-2, 0], [-1, 0]], [[-1, 0], [2, 0]]])
def test_rank_one_closed_form(blocks, rng):
    structure = as_structure(blocks)
    for _ in range(3):
        a, b, M = _rank_one_problem(structure, rng)
        exact = _rank_one_mu(a, b, blocks)
        upper = lr.mu_upper_bound(M, blocks)
        lower = lr.mu_lower_bound(M, blocks)
        assert upper.crosscheck.agree, upper.crosscheck.summary()
        assert upper.value == pytest.approx(exact, rel=1e-6)         # the D-G bound is exact for rank one
        assert lower.value <= exact * (1 + 1e-9)
        if lower.value > 0:
            assert lower.residual < 1e-8


def test_destabilising_delta_is_real_on_real_blocks(rng):
    blocks = [[-1, 0], [-2, 0], [1, 1]]
    structure = as_structure(blocks)
    M = rng.standard_normal((4, 4)) + 1j * rng.standard_normal((4, 4))
    lower = lr.mu_lower_bound(M, blocks)
    assert lower.value > 0
    D = lower.delta
    for block, cs in zip(structure.blocks[:2], structure.col_slices[:2]):
        part = D[cs, cs]
        assert np.allclose(part.imag, 0, atol=1e-12) and np.allclose(part, part[0, 0] * np.eye(block.rows))
    assert np.linalg.svd(np.eye(4) - M @ D, compute_uv=False)[-1] < 1e-8
    assert np.linalg.norm(D, 2) == pytest.approx(1 / lower.value, rel=1e-12)


def test_real_diagonal_cases_by_hand():
    # det(I − diag(2j, 3)·diag(δ1, δ2)) = (1 − 2jδ1)(1 − 3δ2): only δ2 = 1/3 is real, so μ = 3
    M = np.diag([2j, 3.0])
    assert lr.mu_upper_bound(M, [[-1, 0], [-1, 0]]).value == pytest.approx(3.0, rel=1e-6)
    assert lr.mu_lower_bound(M, [[-1, 0], [-1, 0]]).value == pytest.approx(3.0, rel=1e-9)
    assert lr.mu_upper_bound(M, [[1, 1], [1, 1]]).value == pytest.approx(3.0, rel=1e-9)
    # [[0, a], [b, 0]]: det = 1 − ab δ1δ2 = 0 needs δ1δ2 = 1/(ab): μ = sqrt(|ab|) for real a, b of either sign
    for b in (8.0, -8.0):
        M = np.array([[0.0, 2.0], [b, 0.0]])
        assert lr.mu_upper_bound(M, [[-1, 0], [-1, 0]]).value == pytest.approx(4.0, rel=1e-6)
        assert lr.mu_lower_bound(M, [[-1, 0], [-1, 0]]).value == pytest.approx(4.0, rel=1e-9)
    # one repeated real block: μ is the largest real eigenvalue's modulus, 0 for rotations
    assert lr.mu_upper_bound(np.array([[0.0, 1.0], [-1.0, 0.0]]), [[-2, 0]]).value == 0.0
    assert lr.mu_upper_bound(np.diag([2.0, -5.0]), [[-2, 0]]).value == pytest.approx(5.0)


def test_real_mu_is_discontinuous_and_the_bounds_do_not_overclaim():
    # μ((1 + jε)I) = 1 at ε = 0 and 0 for every ε ≠ 0 with two real blocks (δᵢ(1 + jε) = 1 has no real root)
    blocks = [[-1, 0], [-1, 0]]
    at_zero = np.eye(2, dtype=complex)
    assert lr.mu_lower_bound(at_zero, blocks).value == pytest.approx(1.0, rel=1e-12)
    assert lr.mu_upper_bound(at_zero, blocks).value == pytest.approx(1.0, rel=1e-6)
    for eps in (1e-1, 1e-3):
        M = (1 + 1j * eps) * np.eye(2)
        upper, lower = lr.mu_upper_bound(M, blocks), lr.mu_lower_bound(M, blocks)
        assert lower.value == 0.0 and lower.delta is None             # no real Δ exists: none is claimed
        assert upper.value < 1e-3 and upper.crosscheck.agree          # the G term proves it
        assert lr.mu_upper_bound(M, [[1, 1], [1, 1]]).value == pytest.approx(abs(1 + 1j * eps))


def _random_structure(rng):
    blocks = []
    for _ in range(rng.integers(1, 4)):
        kind = rng.integers(3)
        size = int(rng.integers(1, 3))
        blocks.append([-size, 0] if kind == 0 else [size, 0] if kind == 1 else [size, size])
    if not any(b[0] < 0 for b in blocks):
        blocks[0] = [-abs(blocks[0][0]), 0]
    return blocks


@pytest.mark.parametrize("batch", range(4))
def test_lower_never_above_upper_on_random_mixed_structures(batch):
    """200 random mixed structures in four batches of 50 (parallel workers share them out)."""
    rng = np.random.default_rng(20261213 + batch)
    checked = 0
    while checked < 50:
        blocks = _random_structure(rng)
        structure = as_structure(blocks)
        M = rng.standard_normal((structure.m_rows, structure.m_cols)) \
            + 1j * rng.standard_normal((structure.m_rows, structure.m_cols))
        upper = lr.mu_upper_bound(M, blocks, method="fast", check=False)
        lower = lr.mu_lower_bound(M, blocks, n_random=1)
        complex_upper = lr.mu_upper_bound(M, [[abs(r), c] for r, c in blocks], method="fast", check=False)
        assert lower.value <= upper.value * (1 + 1e-9), (blocks, lower.value, upper.value)
        assert upper.value <= complex_upper.value * (1 + 1e-9)         # G = 0 is the complex bound
        checked += 1


def test_routes_agree_and_bounds_are_invariant_under_commuting_scalings(rng):
    blocks = [[-1, 0], [-2, 0], [2, 2]]
    structure = as_structure(blocks)
    M = rng.standard_normal((5, 5)) + 1j * rng.standard_normal((5, 5))
    base = lr.mu_upper_bound(M, blocks)
    assert base.crosscheck.agree, base.crosscheck.summary()
    for _ in range(3):
        # D in the commutant: scalars on the 1×1 real and the full block, any invertible 2×2 on the repeated one
        S = rng.standard_normal((2, 2)) * np.array([[1.0, 0.0], [0.0, 1e-2]]) + np.eye(2) * 1e-1
        D = np.zeros((5, 5), dtype=complex)
        D[0, 0] = 10 ** rng.uniform(-3, 3)
        D[1:3, 1:3] = S
        D[3:, 3:] = 10 ** rng.uniform(-3, 3) * np.eye(2)
        scaled = D @ M @ np.linalg.inv(D)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            again = lr.mu_upper_bound(scaled, blocks)
        assert again.value == pytest.approx(base.value, rel=1e-5)
        assert lr.mu_lower_bound(scaled, blocks).value <= base.value * (1 + 1e-6)


def test_all_complex_structure_is_the_complex_mu(rng):
    M = rng.standard_normal((3, 3)) + 1j * rng.standard_normal((3, 3))
    complex_result = lr.mu_upper_bound(M, [[1, 1], [2, 0]])
    assert complex_result.method in ("lmi", "fast") and "G" not in complex_result.certificate
    from lmirobust.riccati.mixed_mu import mixed_fast_upper_bound

    value, _, info = mixed_fast_upper_bound(M, as_structure([[1, 1], [2, 0]]))
    assert value == pytest.approx(complex_result.value, rel=1e-6) and info["passes"] == 0


def test_mu_sweep_takes_real_blocks_and_an_executor():
    import concurrent.futures

    import control

    G = control.ss(control.tf([0.5, 0.1], [1, -0.5], 0.1))
    H = control.ss(control.tf([0.2, 0.0], [1, -0.3], 0.1))
    N = control.ss(control.append(G, H))
    N = control.ss(N.A, N.B, N.C, N.D + np.array([[0.0, 0.3], [0.2, 0.0]]), 0.1)
    omega = np.linspace(0, np.pi / 0.1, 6)
    serial = lr.mu_sweep(N, [[-1, 0], [-1, 0]], omega, progress=False)
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        parallel = lr.mu_sweep(N, [[-1, 0], [-1, 0]], omega, executor=pool, progress=False)
    assert np.allclose(serial.upper, parallel.upper, rtol=1e-9)
    assert np.all(serial.lower <= serial.upper * (1 + 1e-9))
    assert serial.peak_check.crosscheck.quantity == "mixed-μ upper bound"


@pytest.mark.parametrize("blocks", [[[-1, 0], [2, 2]], [[-2, 0], [1, 2]], [[-1, 0], [-1, 0], [2, 1]],
                                    [[-1, 0], [2, 0], [1, 1]], [[-3, 0], [-1, 0]]])
def test_lower_bound_is_exact_on_rank_one_problems(blocks):
    """With the local refinement (lmirobust.mu.refine) the lower bound reaches μ's closed form on rank-one M to
    1e-6 (it is a convex problem there), with a verified destabilising Δ of the right structure."""
    structure = as_structure(blocks)
    rng = np.random.default_rng(sum(map(sum, blocks)) + 11)
    for _ in range(8):
        a, b, M = _rank_one_problem(structure, rng)
        exact = _rank_one_mu(a, b, blocks)
        lower = lr.mu_lower_bound(M, blocks)
        assert lower.value == pytest.approx(exact, rel=1e-6), (lower.method, lower.value, exact)
        D = lower.delta
        assert np.linalg.svd(np.eye(structure.m_rows) - M @ D, compute_uv=False)[-1] < 1e-8
        for block, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
            part = D[cs, rs]
            if block.real:
                assert np.allclose(part, part[0, 0].real * np.eye(block.rows), atol=1e-14)
            elif block.scalar:
                assert np.allclose(part, part[0, 0] * np.eye(block.rows), atol=1e-14)
        assert np.linalg.norm(D, 2) == pytest.approx(1 / lower.value, rel=1e-9)
