"""Disk margins (margins.py): against python-control's disk_margins, both routes, what the margins promise."""

import control
import numpy as np
import pytest

import lmirobust as lr

LOOPS = {
    "first order": control.tf([0.5], [1, -0.5], 1.0),
    "lightly damped": control.tf([0.2, 0.1], [1, -1.3, 0.5], 0.1),
    "integrator": control.tf([0.05, 0.04], [1, -1.9, 0.9], 0.1),
}


@pytest.mark.parametrize("name", sorted(LOOPS))
@pytest.mark.parametrize("skew", [0.0, 1.0, -0.5])
def test_siso_margin_equals_python_control_on_a_dense_grid(name, skew):
    """python-control evaluates the margin on a grid (its minimum over the grid is ≥ the true one); ours is
    the certified H∞ peak: equal to 1e-5, never above, and the gain (in dB, smaller side) and phase agree."""
    L = LOOPS[name]
    omega = np.linspace(1e-5, np.pi / L.dt, 40001)
    dm_ref, dgm_db, dpm = control.disk_margins(L, omega, skew=skew)
    dm = lr.diskmargin(L, skew)
    assert dm.alpha == pytest.approx(dm_ref, rel=1e-5) and dm.alpha <= dm_ref * (1 + 1e-9)
    lo, hi = dm.gain_margin
    with np.errstate(divide="ignore"):          # g_min = 0: an infinite decrease margin, as python-control says
        decades = -np.log10(lo) if not np.isfinite(hi) else min(np.log10(hi), -np.log10(lo))
    assert 20 * decades == pytest.approx(dgm_db, rel=1e-4)
    assert dm.phase_margin == pytest.approx(dpm, rel=1e-4)
    assert str(dm).startswith("disk margin α = ")


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_both_routes_agree(name):
    a, b = lr.diskmargin(LOOPS[name], method="pencil"), lr.diskmargin(LOOPS[name], method="lmi")
    assert b.alpha == pytest.approx(a.alpha, rel=2e-6)


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_gains_inside_the_disk_keep_the_loop_stable(name):
    """The disk contains the real gains (g_min, g_max): the loop with L·g is stable just inside them, and
    the classical gain margin is at least the disk-based one."""
    L = control.ss(LOOPS[name])
    lo, hi = lr.diskmargin(L).gain_margin
    for g in (lo * 1.001, hi * 0.999 if np.isfinite(hi) else 1e3):
        assert lr.feedback_loop(L * g, control.ss([], [], [], [[1.0]], L.dt), sign=-1).stable
    gm = control.stability_margins(L)[0]
    assert gm >= hi * (1 - 1e-6)


def test_mimo_loop_at_a_time_and_multiloop_bracket():
    """Loop-at-a-time margins are those of S_ii; the multiloop margin (independent disks in both channels)
    is bracketed and cannot exceed any loop-at-a-time margin; a perturbation inside the certified disk in
    both channels at once keeps the loop stable."""
    dt = 0.05
    P = lr.c2d(control.ss([[0, 10], [-10, 0]], np.eye(2), [[1, 10], [-10, 1]], np.zeros((2, 2))), dt)
    L = P * control.ss([], [], [], [[1, -2], [0, 1]], dt)
    dm = lr.diskmargin(L)
    assert len(dm.loop_at_a_time) == 2
    S = control.feedback(control.ss([], [], [], np.eye(2), dt), L)
    for i, channel in enumerate(dm.loop_at_a_time):
        assert channel.alpha == pytest.approx(1 / lr.hinf_norm(S[i, i] - 0.5).value, rel=1e-9)
        assert dm.alpha <= channel.alpha * (1 + 1e-9)
    assert 0 < dm.alpha <= dm.upper
    # both channels multiplied by the disk's gains at 0.95 α: f = (1 + δ/2)/(1 − δ/2), δ = ±0.95 α
    for delta in (0.95 * dm.alpha, -0.95 * dm.alpha, 0.95j * dm.alpha):
        f = (1 + delta / 2) / (1 - delta / 2)
        F = np.diag([f, np.conj(f)])
        A, B, C, D = (np.asarray(X) for X in (L.A, L.B, L.C, L.D))
        closed = A - B @ F @ np.linalg.solve(np.eye(2) + D @ F, C)     # u = −F y through L
        assert np.max(np.abs(np.linalg.eigvals(closed))) < 1


def test_unstable_loop_has_no_margin():
    dm = lr.diskmargin(control.tf([3.0], [1, -0.5], 1.0))         # closed-loop pole at −2.5
    assert dm.alpha == 0.0 and dm.gain_margin == (1.0, 1.0)


def test_bad_inputs():
    with pytest.raises(lr.InvalidOptionError, match="square"):
        lr.diskmargin(control.ss([[0.5]], [[1.0]], [[1.0], [1.0]], [[0.0], [0.0]], 1.0))
    with pytest.raises(lr.TimebaseError):
        lr.diskmargin(control.tf([1.0], [1.0, 1.0]))


def test_plant_and_controller_give_the_input_and_output_margins():
    """``diskmargin(P, C)`` as MATLAB: the loop broken at the plant input (C P) and at its output (P C), negative
    feedback by default; ``sign=+1`` for the library's own ``u = C y``; equal for SISO."""
    dt = 0.1
    P = lr.c2d(control.ss([[0, 1], [-2, -0.5]], [[0, 1], [1, 0]], [[1, 0], [0, 1]], np.zeros((2, 2))), dt)
    C = control.ss([], [], [], [[1.5, 0.2], [0.0, 0.8]], dt)
    at_input, at_output = lr.diskmargin(P, C)
    assert at_input.alpha == pytest.approx(lr.diskmargin(C * P).alpha, rel=1e-12)
    assert at_output.alpha == pytest.approx(lr.diskmargin(P * C).alpha, rel=1e-12)
    assert abs(at_input.alpha - at_output.alpha) > 1e-3                    # MIMO: the two places differ
    flipped = lr.diskmargin(P, -1.0 * C, sign=+1)
    assert flipped[0].alpha == pytest.approx(at_input.alpha, rel=1e-12)
    G, K = LOOPS["lightly damped"], control.tf([1.0], [1.0], 0.1)
    siso = lr.diskmargin(G, K)
    assert siso[0].alpha == pytest.approx(siso[1].alpha, rel=1e-9) == lr.diskmargin(G).alpha
    assert lr.diskmargin(G, 1.0).skew == 1.0                                # a number is the skew


@pytest.mark.parametrize("seed", range(3))
def test_margins_are_invariant_under_state_coordinates_and_diagonal_channel_scaling(seed):
    """Disk margins are properties of the loop: a state similarity of condition ~1e8 changes nothing, and
    the loop-at-a-time and multiloop margins (diagonal Δ) do not move under L → D L D⁻¹ with a diagonal D
    of condition 1e4 (it commutes with the structure)."""
    rng = np.random.default_rng(seed)
    dt = 0.05
    P = lr.c2d(control.ss([[0, 10], [-10, 0]], np.eye(2), [[1, 10], [-10, 1]], np.zeros((2, 2))), dt)
    L = control.ss(P * control.ss([], [], [], [[1, -2], [0, 1]], dt))
    base = lr.diskmargin(L)
    Q, _ = np.linalg.qr(rng.standard_normal((L.nstates, L.nstates)))
    T = Q @ np.diag(np.logspace(0, 4, L.nstates))
    Ti = np.linalg.inv(T)
    moved = lr.diskmargin(control.ss(Ti @ L.A @ T, Ti @ L.B, L.C @ T, L.D, dt))
    D = np.diag([1.0, 10.0 ** rng.uniform(-4, 4)])
    scaled = lr.diskmargin(control.ss(L.A, L.B @ np.linalg.inv(D), D @ L.C, D @ L.D @ np.linalg.inv(D), dt))
    for other in (moved, scaled):
        for a, b in zip(other.loop_at_a_time, base.loop_at_a_time):
            assert a.alpha == pytest.approx(b.alpha, rel=1e-6)
        assert other.upper == pytest.approx(base.upper, rel=1e-3)
        assert other.alpha <= base.upper * (1 + 1e-6) and base.alpha <= other.upper * (1 + 1e-6)
