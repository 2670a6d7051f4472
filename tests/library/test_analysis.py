"""H∞ and H2 norms: published values, SLICOT and python-control as oracles, both routes against each other."""

import control
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lmirobust as lr
from conftest import matlab_mimo_example, random_stable, slycot_hinf

s = control.tf("s")


# --- published values -------------------------------------------------------------------------------
# python-control's sysnorm_test.py lists discrete norms computed in MATLAB.

def test_matlab_first_order_zoh():
    G = control.sample_system(1 / (s + 1), 0.1)
    assert lr.hinf_norm(G).value == pytest.approx(1.0, rel=1e-12)
    assert lr.h2_norm(G).value == pytest.approx(0.223513699524858, rel=2e-8)


def test_matlab_third_order_mimo():
    G = matlab_mimo_example()
    assert lr.hinf_norm(G).value == pytest.approx(4.276759162964228, rel=1e-12)
    assert lr.h2_norm(G).value == pytest.approx(0.707434962289554, rel=1e-12)
    assert lr.hinf_norm(G, method="lmi").value == pytest.approx(4.276759162964228, rel=1e-6)
    assert lr.h2_norm(G, method="lmi").value == pytest.approx(0.707434962289554, rel=1e-6)


@pytest.mark.parametrize("a", [0.9, -0.9, 0.3])
def test_first_order_closed_forms(a):
    # G = b/(z - a): ‖G‖∞ = |b|/(1 - |a|) at z = sign(a), ‖G‖₂² = b²/(1 - a²) (textbook).
    b, dt = 0.7, 0.1
    G = control.ss([[a]], [[b]], [[1.0]], [[0.0]], dt)
    res = lr.hinf_norm(G)
    assert res.value == pytest.approx(b / (1 - abs(a)), rel=1e-12)
    assert res.frequency == pytest.approx(0.0 if a > 0 else np.pi / dt, abs=1e-9)
    assert lr.h2_norm(G).value == pytest.approx(b / np.sqrt(1 - a * a), rel=1e-12)


def test_static_gain_and_fir():
    D = np.array([[1.0, 2.0], [3.0, 4.0]])
    assert lr.hinf_norm(control.ss([], [], [], D, 0.1)).value == pytest.approx(np.linalg.norm(D, 2), rel=1e-14)
    assert lr.h2_norm(control.ss([], [], [], D, 0.1)).value == pytest.approx(np.linalg.norm(D), rel=1e-14)
    # FIR 1 + 2z⁻¹ + 3z⁻² + 0.5z⁻³ (poles at z = 0): peak 6.5 at DC, H2 = sqrt(1 + 4 + 9 + 0.25)
    fir = control.ss(control.tf([1, 2, 3, 0.5], [1, 0, 0, 0], 1))
    for method in ("pencil", "lmi"):
        assert lr.hinf_norm(fir, method=method).value == pytest.approx(6.5, rel=1e-8)
    for method in ("gramian", "lmi"):
        assert lr.h2_norm(fir, method=method).value == pytest.approx(np.sqrt(14.25), rel=1e-8)


def test_unstable_and_marginal_systems_are_infinite():
    for G in (control.sample_system(1 / (1 - s), 0.1), control.ss(control.tf([1], [1, -1], 0.1)),
              control.sample_system(1 / (s**2 + 1), 0.1)):
        for method in ("pencil", "lmi"):
            assert lr.hinf_norm(G, method=method).value == np.inf
        for method in ("gramian", "lmi"):
            assert lr.h2_norm(G, method=method).value == np.inf


# --- hard but ordinary plants -------------------------------------------------------------------------

HARD = {
    "near-integrator weight 1/(s+1e-6), Tustin": lr.c2d((s / 2 + 1) / (s + 1e-6), 0.1, method="bilinear"),
    "Skogestad A=1e-4 weight": lr.c2d((s / 2 + 1) / (s + 1e-4), 0.1, method="bilinear"),
    "lightly damped, zeta=1e-4": control.ss(control.sample_system(1 / (s**2 + 2e-4 * s + 1), 0.05)),
    "pole at z=-0.999": control.ss(control.tf([1], [1, 0.999], 0.1)),
    "B and C spread over 8 decades": control.ss(np.diag([0.5, 0.9, 0.99]), [[1e4], [1], [1e-4]],
                                                [[1e-4, 1, 1e4]], [[0]], 0.1),
}


@pytest.mark.parametrize("name", sorted(HARD))
def test_hard_plants_both_routes(name):
    G = HARD[name]
    ref, _ = slycot_hinf(G)
    pencil = lr.hinf_norm(G)
    assert pencil.value == pytest.approx(ref, rel=1e-9)
    assert lr.hinf_norm(G, method="lmi").value == pytest.approx(ref, rel=1e-6)


def test_lightly_damped_peak_frequency():
    G = HARD["lightly damped, zeta=1e-4"]
    res = lr.hinf_norm(G)
    assert res.frequency == pytest.approx(1.0, rel=1e-6)
    assert res.value == pytest.approx(5000, rel=1e-3)
    assert res.certificate["upper"] <= res.value * (1 + 1e-6)


@pytest.mark.parametrize("seed", [58, 61, 111])
def test_hinf_lmi_certifies_three_sharp_resonances_near_the_circle(seed):
    """The modes of SLICOT AB13DD's documentation example and a third (ζ = 1e-5 … 1.4e-4), ZOH-sampled: poles
    within 5e-7 … 2e-6 of the circle and peaks of 4e4–8e4.  The fixed-level bounded-real SDP left its
    certificate 1e-12 infeasible; its correction SDP certifies σ̄(1 + 5e-7)."""
    rng = np.random.default_rng(seed)
    A = np.zeros((6, 6))
    for k, (w2, c) in enumerate(((0.5, 2e-4), (1.0, 2e-5), (2.0, 2e-4 * np.sqrt(2.0)))):
        A[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[0.0, 1.0], [-w2, -c]]
    m, p = rng.integers(1, 3), rng.integers(1, 3)
    G = control.sample_system(control.ss(A, rng.standard_normal((6, m)), rng.standard_normal((p, 6)),
                                         rng.standard_normal((p, m))), rng.uniform(0.05, 0.5), method="zoh")
    exact = lr.hinf_norm(G).value
    lmi = lr.hinf_norm(G, method="lmi")
    assert exact > 1e4 and lmi.value == pytest.approx(exact, rel=2e-6)
    assert lmi.value >= exact * (1 - 1e-9)                  # an upper bound, certified by its P
    assert lr.verify(lmi).passed


def test_h2_lmi_refuses_rather_than_misleads_when_ill_conditioned():
    G = HARD["lightly damped, zeta=1e-4"]
    exact = lr.h2_norm(G).value
    try:
        value = lr.h2_norm(G, method="lmi").value
    except lr.SolverError as err:
        assert "does not bound the Gramian" in str(err)
    else:
        assert value == pytest.approx(exact, rel=1e-5)


# --- external oracles ----------------------------------------------------------------------------------

def test_pencil_equals_slycot_ab13dd_on_random_systems(rng):
    worst = 0.0
    for _ in range(60):
        n, m, p = rng.integers(1, 16), rng.integers(1, 4), rng.integers(1, 4)
        G = random_stable(rng, n, m, p, feedthrough=bool(rng.integers(2)))
        ref, fref = slycot_hinf(G)
        res = lr.hinf_norm(G)
        worst = max(worst, abs(res.value - ref) / ref)
    assert worst <= 1e-8


def test_h2_equals_python_control(rng):
    for _ in range(20):
        G = random_stable(rng, int(rng.integers(1, 10)), 2, 2)
        assert lr.h2_norm(G).value == pytest.approx(control.norm(G, 2), rel=1e-9)


# --- the two routes against each other (property tests) ---------------------------------------------

systems = st.builds(
    lambda seed, n, m, p, d: random_stable(np.random.default_rng(seed), n, m, p, feedthrough=d),
    st.integers(0, 2**32 - 1), st.integers(1, 12), st.integers(1, 3), st.integers(1, 3), st.booleans())


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems)
def test_pencil_and_lmi_agree(G):
    cc = lr.crosscheck(lr.hinf_norm, G)
    assert cc.rel_gap <= 1e-6, cc.summary()
    assert lr.verify(cc.lmi).passed


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems)
def test_gramian_and_lmi_agree(G):
    cc = lr.crosscheck(lr.h2_norm, G)
    assert cc.rel_gap <= 1e-6, cc.summary()


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 8), st.floats(1.0, 1.5))
def test_unstable_gives_inf_by_both(seed, n, radius):
    G = random_stable(np.random.default_rng(seed), n, 2, 2)
    rho = lr.spectral_radius(G.A)
    G = control.ss(G.A * radius / rho, G.B, G.C, G.D, G.dt)
    assert lr.hinf_norm(G).value == np.inf and lr.hinf_norm(G, method="lmi").value == np.inf
    assert lr.h2_norm(G).value == np.inf and lr.h2_norm(G, method="lmi").value == np.inf


def test_norm_is_invariant_under_state_transformation(rng):
    G = random_stable(rng, 6, 2, 3)
    T = rng.standard_normal((6, 6)) + 3 * np.eye(6)
    Ti = np.linalg.inv(T)
    G2 = control.ss(Ti @ G.A @ T, Ti @ G.B, G.C @ T, G.D, G.dt)
    assert lr.hinf_norm(G2).value == pytest.approx(lr.hinf_norm(G).value, rel=1e-9)
    assert lr.h2_norm(G2).value == pytest.approx(lr.h2_norm(G).value, rel=1e-9)


def test_sample_time_scales_the_frequency_not_the_value():
    G1 = control.ss(control.tf([0.3, 0.1], [1, -0.2, 0.8], 1.0))
    G2 = control.ss(G1.A, G1.B, G1.C, G1.D, 0.01)
    r1, r2 = lr.hinf_norm(G1), lr.hinf_norm(G2)
    assert r1.value == pytest.approx(r2.value, rel=1e-12)
    assert r2.frequency == pytest.approx(r1.frequency / 0.01, rel=1e-9)


def test_hinf_norm_below_agrees_with_the_norm(rng):
    # the γ-iteration's acceptance test: one pencil QZ plus midpoint checks when candidates appear
    from lmirobust.riccati.norms import hinf_norm_below

    systems = [random_stable(rng, int(rng.integers(1, 8)), 2, 2, radius=(0.3, 0.99)) for _ in range(10)]
    # a weight pole at 1 − 1e-7 that hardly reaches the output (mixed-sensitivity plants with A = 1e-6)
    systems.append(control.ss(np.diag([1 - 1e-7, 0.5]), [[1e-4], [1.0]], [[1e-4, 1.0]], [[0.0]], 0.1))
    for G in systems:
        value = lr.hinf_norm(G, method="pencil").value
        A, B, C, D = (np.asarray(M) for M in (G.A, G.B, G.C, G.D))
        assert hinf_norm_below(A, B, C, D, value * (1 + 1e-6))
        assert not hinf_norm_below(A, B, C, D, value * (1 - 1e-6))
    unstable = control.ss([[1.01]], [[1.0]], [[1.0]], [[0.0]], 1.0)
    assert not hinf_norm_below(unstable.A, unstable.B, unstable.C, unstable.D, 1e6)


# --- the LMI route near the unit circle (Lyapunov coordinates, certified near the attained σ̄) --------------

def _pole_pair_near_circle(rng, margin):
    A = rng.standard_normal((5, 5))
    A *= rng.uniform(0.1, 0.95) / np.max(np.abs(np.linalg.eigvals(A)))
    th = rng.uniform(0.05, 3.1)
    A[:2, :2] = (1 - margin) * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    A[:2, 2:] = 0
    return control.ss(A, rng.standard_normal((5, 2)), rng.standard_normal((2, 5)), rng.standard_normal((2, 2)), 1)


@pytest.mark.parametrize("seed", range(6))
def test_hinf_lmi_with_a_pole_pair_within_1e_6_of_the_circle(seed):
    # before the Lyapunov coordinates the SDP was refused on 28 of 30 such plants
    G = _pole_pair_near_circle(np.random.default_rng(seed), 1e-6)
    lmi, pencil = lr.hinf_norm(G, method="lmi"), lr.hinf_norm(G)
    assert pencil.value * (1 - 1e-9) <= lmi.value <= pencil.value * (1 + 2e-6)      # 1e-9: the rounding of σ̄
    assert lr.verify(lmi).passed


def test_hinf_lmi_on_sharp_resonances_is_certified_at_the_attained_level():
    # three resonances of damping 1e-5..1.4e-4, ZOH: the γ-minimisation stops 3 % above the norm, and the
    # certificate is found by the feasibility SDP at the level the frequency sweep attains
    A = np.zeros((6, 6))
    for k, (w2, c) in enumerate(((0.5, 2e-4), (1.0, 2e-5), (2.0, 2e-4 * np.sqrt(2.0)))):
        A[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[0.0, 1.0], [-w2, -c]]
    rng = np.random.default_rng(8)
    G = control.sample_system(control.ss(A, rng.standard_normal((6, 1)), rng.standard_normal((1, 6)), [[0.3]]),
                              0.2, method="zoh")
    lmi, pencil = lr.hinf_norm(G, method="lmi"), lr.hinf_norm(G)
    assert pencil.value * (1 - 1e-9) <= lmi.value <= pencil.value * (1 + 2e-6)      # 1e-9: the rounding of σ̄
    P = lmi.certificate["P"]
    Ar, Br, Cr, Dr = lmi.certificate["realization"]
    from lmirobust.lmi.norms import brl_matrix
    M = brl_matrix(Ar, Br, Cr, Dr, P, lmi.value - lmi.certificate["truncation_bound"])
    assert np.max(np.linalg.eigvalsh((M + M.T) / 2)) <= 0


@pytest.mark.parametrize("seed", range(3))
def test_hinf_lmi_near_the_circle_is_invariant_under_coordinates_and_io_scaling(seed):
    # state coordinates of condition ~1e8 (powers of 2 times an orthogonal Q) and B → kB, C → C/k
    rng = np.random.default_rng(100 + seed)
    G = _pole_pair_near_circle(rng, 1e-5)
    Q, _ = np.linalg.qr(rng.standard_normal((5, 5)))
    e = np.round(rng.uniform(0, 26.5, 5))
    T, Ti = Q * np.exp2(e)[None, :], np.exp2(-e)[:, None] * Q.T
    k = 1e4
    moved = control.ss(Ti @ G.A @ T, k * (Ti @ G.B), (G.C @ T) / k, G.D, G.dt)
    reference = lr.hinf_norm(G).value
    value = lr.hinf_norm(moved, method="lmi").value
    assert reference * (1 - 1e-9) <= value <= reference * (1 + 2e-6)
