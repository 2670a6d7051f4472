"""h2hinfsyn (LMI only): reductions to the closed forms, certified bounds, regions, invariance; the LMI layer."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust import lmi
from lmirobust.regions import damping, disc, halfplane_pair
from conftest import scaled_similarity


def random_plant(seed, n=None, nw=2, nu=1, nz=3, ny=1):
    """A random generalized plant, unstable for most seeds, D22 = 0, ``nz`` performance outputs."""
    rng = np.random.default_rng(seed)
    n = n or 2 + seed % 4
    A = rng.standard_normal((n, n))
    A *= rng.uniform(0.6, 1.25) / np.max(np.abs(np.linalg.eigvals(A)))
    D = rng.standard_normal((nz + ny, nw + nu))
    D[nz:, nw:] = 0
    return control.ss(A, rng.standard_normal((n, nw + nu)), rng.standard_normal((nz + ny, n)), D, 1.0)


SEEDS = range(20)


@pytest.mark.parametrize("seed", SEEDS)
def test_hinf_channel_alone_is_the_riccati_optimum(seed):
    P = random_plant(seed)
    res = lr.h2hinfsyn(P, 1, 1, 0, weights=(1.0, 0.0))
    riccati = lr.hinf_syn(P, 1, 1, method="riccati", check=False)
    assert res.h2 is None
    assert res.hinf.achieved <= res.hinf.bound * (1 + 1e-6)
    assert res.hinf.bound == pytest.approx(riccati.gamma_opt, rel=1e-4)
    assert res.bracket[0] <= res.bracket[1] and res.gap <= 3e-4, res.summary()


@pytest.mark.parametrize("seed", SEEDS)
def test_h2_channel_alone_is_the_riccati_optimum(seed):
    P = random_plant(seed)
    res = lr.h2hinfsyn(P, 1, 1, 3, weights=(0.0, 1.0))
    riccati = lr.h2_syn(P, 1, 1, method="riccati", check=False)
    assert res.hinf is None
    assert res.h2.achieved <= res.h2.bound * (1 + 1e-6)
    assert res.h2.bound == pytest.approx(riccati.gamma_opt, rel=1e-4)


def test_hinf_alone_reproduces_the_published_sb10dd_example():
    """SLICOT SB10DD's documented example (6 states, 2 × 2 control loop) runs at γ = 111.294, just above the
    optimum 111.2934 (the Riccati bisection; the published controller is checked in test_synthesis)."""
    from test_synthesis import SB10DD_A, SB10DD_B, SB10DD_C, SB10DD_D
    P = control.ss(SB10DD_A, SB10DD_B, SB10DD_C, SB10DD_D, 1.0)
    res = lr.h2hinfsyn(P, 2, 2, 0, weights=(1.0, 0.0))
    assert res.hinf.bound == pytest.approx(111.294, rel=1e-4)
    assert res.hinf.bound == pytest.approx(lr.hinf_syn(P, 2, 2, method="riccati", check=False).gamma_opt, rel=1e-4)
    assert res.hinf.achieved <= res.hinf.bound


@pytest.mark.xfail(strict=True, raises=lr.SolverError,
                   reason="known limit: the full change-of-variables SDP fails at a weight pole z = 1 − 5e-6 in every "
                          "coordinate system tried (hinf_syn's projected LMI solves it)")
def test_hinf_alone_on_the_mit_near_integrator_example():
    """The MIT 16.323 mixed-sensitivity example (tests of RobustAndOptimalControl.jl), published γ = 0.923430."""
    def bilinear(sys):
        return control.sample_system(control.ss(sys), 0.005, method="bilinear")
    G = bilinear(control.tf([200], [0.025, 1.0025, 10.1, 1]))
    WS = bilinear(control.tf([1 / 1.5, 10], [1, 1e-3]))
    res = lr.h2hinfsyn(lr.mixsyn_plant(G, WS, 0.1), None, None, 0, weights=(1.0, 0.0))
    assert res.hinf.bound == pytest.approx(0.923430124918, abs=1e-3)


@pytest.mark.parametrize("seed", range(6))
def test_mixed_design_bounds_hold_and_the_bracket_contains_the_design(seed):
    P = random_plant(seed)
    res = lr.h2hinfsyn(P, 1, 1, 1)
    for ch in (res.hinf, res.h2):
        assert ch.achieved <= ch.bound * (1 + 1e-6)
        assert ch.optimum <= ch.achieved * (1 + 1e-6)
    lo, hi = res.bracket
    assert lo <= hi <= res.sdp_objective * (1 + 1e-5)
    assert res.certificate.passed
    assert max(abs(res.poles)) < 1
    # the closed loop recomputed independently of the result's own numbers
    cl = lr.lft(P, res.controller, 1, 1)
    assert lr.hinf_norm(cl[:2, :]).value == pytest.approx(res.hinf.achieved, rel=1e-8)
    assert lr.h2_norm(cl[2:, :]).value == pytest.approx(res.h2.achieved, rel=1e-8)


def test_h2_cap_trades_against_hinf():
    """Capping the H2 norm below its value in the H∞-optimal design raises the H∞ level, and the cap holds."""
    P = random_plant(3)
    free = lr.h2hinfsyn(P, 1, 1, 1, weights=(1.0, 0.0))
    cap = 0.9 * free.h2.achieved
    capped = lr.h2hinfsyn(P, 1, 1, 1, weights=(1.0, 0.0), h2_max=cap)
    assert capped.h2.achieved < cap and capped.h2.bound < cap * (1 + 1e-6)
    assert capped.hinf.achieved >= free.hinf.bound * (1 - 1e-6)


@pytest.mark.parametrize("seed", range(8))
def test_a_region_containing_the_unit_disc_adds_nothing(seed):
    P = random_plant(seed)
    plain = lr.h2hinfsyn(P, 1, 1, 1)
    wide = lr.h2hinfsyn(P, 1, 1, 1, region=disc(0.2, 1.3))
    assert wide.sdp_objective == pytest.approx(plain.sdp_objective, rel=2e-5)


@pytest.mark.parametrize("seed", range(6))
def test_disc_region_holds_on_the_closed_loop_poles(seed):
    P = random_plant(seed)
    plain = lr.h2hinfsyn(P, 1, 1, 1)
    radius = 0.8 * max(abs(plain.poles))
    res = lr.h2hinfsyn(P, 1, 1, 1, region=disc(0.0, radius))
    assert max(abs(res.poles)) < radius
    assert res.sdp_objective >= plain.sdp_objective * (1 - 1e-6)       # a tighter region cannot help


def test_damping_region_holds_and_its_polygon_lies_inside_the_spiral():
    zeta = 0.4
    region = damping(zeta, segments=10)
    rng = np.random.default_rng(1)
    z = rng.uniform(-1, 1, 20000) + 1j * rng.uniform(-1, 1, 20000)
    inside = z[region.margin(z) > 0]
    s = np.log(inside)                                                 # principal branch: |arg z| ≤ π
    assert np.all(-s.real / np.abs(s) >= zeta - 1e-12)                 # damping ratio of e^{sT}
    P = random_plant(2)
    res = lr.h2hinfsyn(P, 1, 1, 1, region=[region, disc(0.0, 0.95)])
    s = np.log(res.poles.astype(complex))
    assert np.all(-s.real / np.abs(s) >= zeta) and max(abs(res.poles)) < 0.95


def test_invariant_under_state_coordinates_and_channel_scaling():
    rng = np.random.default_rng(7)
    P = random_plant(4, n=4)
    base = lr.h2hinfsyn(P, 1, 1, 1)
    T, Ti = scaled_similarity(rng, 4, np.log2(1e6))
    k_u, k_y = 1e3, 1e-2
    B, C, D = Ti @ P.B, P.C @ T, P.D.copy()
    B[:, -1] *= k_u
    D[:, -1] *= k_u
    C[-1, :] *= k_y
    D[-1, :] *= k_y
    other = lr.h2hinfsyn(control.ss(Ti @ P.A @ T, B, C, D, 1.0), 1, 1, 1)
    assert other.sdp_objective == pytest.approx(base.sdp_objective, rel=1e-4)
    assert other.hinf.achieved == pytest.approx(base.hinf.achieved, rel=1e-3)
    assert other.h2.achieved == pytest.approx(base.h2.achieved, rel=1e-3)


def test_bad_inputs():
    P = random_plant(1)
    with pytest.raises(lr.DimensionError, match="nz2"):
        lr.h2hinfsyn(P, 1, 1, 4)
    with pytest.raises(lr.InvalidOptionError, match="nothing to minimise"):
        lr.h2hinfsyn(P, 1, 1, 0, weights=(0.0, 1.0))
    with pytest.raises(lr.InvalidOptionError, match="non-negative"):
        lr.h2hinfsyn(P, 1, 1, 1, weights=(-1.0, 1.0))
    with pytest.raises(lr.InvalidOptionError, match="region"):
        lr.h2hinfsyn(P, 1, 1, 1, region="disc")
    with pytest.raises(lr.TimebaseError):
        lr.h2hinfsyn(control.ss(P.A, P.B, P.C, P.D), 1, 1, 1)
    with pytest.raises(lr.InfeasibleError):
        lr.h2hinfsyn(P, 1, 1, 1, hinf_max=1e-3)
    with pytest.raises(lr.InvalidOptionError):
        disc(0.0, -1.0)
    with pytest.raises(lr.InvalidOptionError):
        damping(1.2)


# --- the public LMI layer ---------------------------------------------------------------------------------


def test_certify_catches_a_violation_of_one_part_in_a_billion():
    """At ``P`` with ``AᵀPA − P = diag(−1, δ)`` the decrease LMI fails for ``δ = +1e-9`` and holds for ``−1e-9``;
    both checks (eigenvalues, exact) say so; the solver's own point passes."""
    A = np.array([[0.9, 0.5], [0.0, 0.7]])
    prob = lmi.LmiProblem("Lyapunov")
    P = prob.symmetric(2, "P")
    prob.lmi(P, ">", np.eye(2), name="P ≻ I")
    prob.lmi(A.T @ P @ A - P, "<", 0, name="decrease")
    prob.minimize(lmi.trace(P))
    assert prob.solve().certify(exact=True).passed
    for delta, holds in ((1e-9, False), (-1e-9, True)):
        X = control.dlyap(A.T, np.diag([1.0, -delta]))        # AᵀXA − X = diag(−1, δ)
        P.value = (X + X.T) / 2
        first, decrease = prob.certify(exact=True).checks
        assert first.holds                                    # P − I ≻ 0 (λ_min(P) ≈ 1.22) is not what decides
        assert decrease.holds is holds and decrease.exact is holds
        assert decrease.min_eig == pytest.approx(-delta, rel=1e-3)


def test_exact_check_decides_what_floating_point_cannot():
    """The 12×12 Hilbert matrix (as rounded to doubles) has λ_min ≈ 1e-16·λ_max, at the eigensolver's resolution;
    lowering its last entry by just more than the exact last pivot of its LDLᵀ makes it indefinite, by just
    less keeps it definite: the rational check tells the two apart."""
    from fractions import Fraction
    n = 12
    H = 1.0 / (np.arange(n)[:, None] + np.arange(n)[None, :] + 1.0)
    assert lmi.exactly_positive_definite(H)
    F = [[Fraction(float(v)) for v in row] for row in H]
    for k in range(n - 1):                                    # the exact Schur complement down to the last pivot
        for i in range(k + 1, n):
            f = F[i][k] / F[k][k]
            for j in range(k + 1, n):
                F[i][j] -= f * F[k][j]
    pivot = float(F[n - 1][n - 1])
    for factor, definite in ((1.01, False), (0.99, True)):
        G = H.copy()
        G[n - 1, n - 1] = float(Fraction(float(H[n - 1, n - 1])) - Fraction(factor * pivot))
        assert lmi.exactly_positive_definite(G) is definite
    assert lmi.exactly_positive_definite(np.zeros((2, 2)), semidefinite=True)
    assert not lmi.exactly_positive_definite(np.array([[0.0, 1.0], [1.0, 0.0]]), semidefinite=True)


def test_bounded_real_lmi_by_the_layer_equals_the_pencil_norm():
    G = control.ss([[0.5, 0.2], [-0.3, 0.8]], [[1.0], [0.5]], [[1.0, -1.0]], [[0.1]], 1.0)
    A, B, C, D = (np.asarray(m) for m in (G.A, G.B, G.C, G.D))
    prob = lmi.LmiProblem("bounded real")
    P, g = prob.symmetric(2, "P"), prob.scalar("g")
    prob.lmi(lmi.block([[P, P @ A, P @ B, None], ["*", P, None, C.T], ["*", "*", np.eye(1), D.T],
                        [None, "*", "*", g * np.eye(1)]]), ">", 0, name="BRL")
    prob.minimize(g)
    prob.solve().centre()
    assert prob.certify(exact=True).passed
    assert np.sqrt(prob.value(g)) == pytest.approx(lr.hinf_norm(G).value, rel=1e-5)
    assert np.sqrt(prob.value(g)) >= lr.hinf_norm(G).value * (1 - 1e-9)


def test_block_sizes_and_errors():
    X = lmi.LmiProblem().symmetric(2)
    M = lmi.block([[X, None], ["*", np.eye(3)]])
    assert M.shape == (5, 5)
    with pytest.raises(lr.DimensionError):
        lmi.block([[X, "*"], ["*", np.eye(3)]])
    with pytest.raises(lr.DimensionError):
        lmi.block([[X], [None, X]])
    with pytest.raises(lr.InvalidOptionError):
        lmi.LmiProblem().lmi(X, "=>", 0)
    with pytest.raises(lr.VerificationError, match="no point"):
        prob = lmi.LmiProblem()
        prob.lmi(prob.symmetric(2), ">", 0)
        prob.certify()


def test_halfplane_pair_region():
    right = halfplane_pair(-1.0, 0.0, -0.2)                      # Re z > 0.2
    assert right.contains([0.5, 0.3 + 0.9j]) and not right.contains([0.1])
    cone = halfplane_pair(1.0, 1.0, 1.0)                          # |Im z| < 1 − Re z
    assert cone.contains([0.0, 0.5 + 0.4j]) and not cone.contains([0.5 + 0.6j])
