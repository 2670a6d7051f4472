"""The moving boundaries process (thesis (4.6)–(4.13)) and its two trial-point generators.

At the current point p^k every inequality gets the moving bound (4.8)

    ε̃ᵢᵏ = εᵢ        if φᵢ(pᵏ) ≤ εᵢ,      ε̃ᵢᵏ = φᵢ(pᵏ)   otherwise,

and a trial p̃ is a *success* (4.9) iff φᵢ(p̃) ≤ ε̃ᵢᵏ for every i — no satisfied inequality becomes
violated and no violated one gets worse — and at least one violated inequality strictly improves
(the boundaries move; without this a search on a plateau would accept forever).  The process ends
when every φᵢ ≤ εᵢ (4.10), when the evaluation budget is spent, or when the steps of the search
have shrunk below ``min_step`` without a success (the point is then as good as this search gets:
the relaxation report says what is left).

Trial points come from one of two schemes:

* ``"simplex"`` — the minimax formulation of (4.11)–(4.13): at iteration k minimise
  Ψₖ(p) = maxᵢ (φᵢ(p) − εᵢ)/gᵢ with gᵢ = φᵢ(pᵏ) − εᵢ for the violated inequalities and gᵢ = δ
  for the satisfied ones, so every unsatisfied index starts equally active (Ψₖ(pᵏ) = 1) and a
  satisfied one that becomes violated costs 1/δ per unit.  The minimiser is scipy's bounded
  Nelder–Mead (``scipy.optimize.minimize(method="Nelder-Mead")``, Gao–Han adaptive coefficients),
  run for a bounded number of evaluations from a simplex of the current step size around pᵏ; the
  next point is the evaluated trial with the smallest Ψₖ among those that pass (4.9) — written
  here, because scipy's minimiser knows nothing of the moving boundaries.
* ``"rosenbrock"`` — Rosenbrock's (1960) method of rotating orthogonal directions, the search of
  the original MBP: a trial along each direction in turn, its step ×3 after a success and ×(−½)
  after a failure, and, once every direction has had a success and a failure, new directions by
  Gram–Schmidt orthogonalisation of the accumulated moves (steepest progress first).  scipy has no
  Rosenbrock search, so it is written here.

Both work in the unit box of :class:`ParameterBox` and clip trials to it.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

__all__ = ["MovingBoundaries", "simplex_search", "rosenbrock_search", "SearchStop"]

_LARGE = 1e30


class SearchStop(Exception):
    """Raised inside a search to end it (admissible point found or budget spent)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


class MovingBoundaries:
    """State of the MBP: current point, its values, the moving bounds and the accepted moves.

    Parameters
    ----------
    evaluate : callable
        ``z → φ`` (array), counting evaluations and raising :class:`SearchStop` when the
        budget is spent.
    bounds : array_like
        εᵢ.
    delta : float
        δ of (4.13).
    on_move : callable
        Called with ``(z, φ)`` at each accepted move.
    """

    def __init__(self, evaluate, bounds, delta, on_move):
        self.evaluate_raw, self.eps, self.delta, self.on_move = evaluate, np.asarray(bounds, float), delta, on_move
        self.z = self.phi = None

    def start(self, z, phi):
        """Set the current point (no move recorded)."""
        self.z, self.phi = np.array(z, float), np.asarray(phi, float)

    def admissible(self, phi=None) -> bool:
        """All inequalities hold (4.10)."""
        phi = self.phi if phi is None else phi
        return bool(np.all(phi <= self.eps))

    def moving_bounds(self) -> np.ndarray:
        """ε̃ᵏ of (4.8)."""
        return np.where(self.phi <= self.eps, self.eps, self.phi)

    def scales(self) -> np.ndarray:
        """g of (4.12)–(4.13)."""
        return np.where(self.phi > self.eps, self.phi - self.eps, self.delta)

    def psi(self, phi) -> float:
        """Ψₖ of (4.11) for the scales of the current point."""
        with np.errstate(invalid="ignore", divide="ignore"):      # inf/inf when every trial so far failed
            value = float(np.max((np.asarray(phi) - self.eps) / self.scales()))
        return value if np.isfinite(value) else _LARGE

    def accepts(self, phi) -> bool:
        """The success test (4.9), with strict progress on some violated inequality."""
        phi = np.asarray(phi)
        if not np.all(phi <= self.moving_bounds()):
            return False
        violated = self.phi > self.eps
        return bool(np.any(phi[violated] < self.phi[violated]))

    def move(self, z, phi):
        """Accept ``z``; stop the search if it is admissible."""
        self.start(z, phi)
        self.on_move(self.z, self.phi)
        if self.admissible():
            raise SearchStop("admissible")

    def trial(self, z):
        """Evaluate a trial; move there if it succeeds. Returns ``(φ, success)``."""
        phi = self.evaluate_raw(z)
        if self.accepts(phi):
            self.move(z, phi)
            return phi, True
        return phi, False


def _axes(q, rng):
    if rng is None:
        return np.eye(q)
    Q, R = np.linalg.qr(rng.standard_normal((q, q)))
    return Q * np.sign(np.diag(R))


def simplex_search(mbp: MovingBoundaries, step: float, min_step: float, rng=None, iteration_evaluations=None):
    """The minimax-simplex MBP (4.11)–(4.13); returns the stop reason (or raises :class:`SearchStop`)."""
    q = mbp.z.size
    iteration_evaluations = iteration_evaluations or 40 * q
    while True:
        best = {}
        z0 = mbp.z.copy()
        psi_of = mbp.psi

        def objective(z):
            z = np.clip(z, 0.0, 1.0)
            phi = mbp.evaluate_raw(z)
            value = psi_of(phi)
            if mbp.accepts(phi) and value < best.get("psi", np.inf):
                best.update(psi=value, z=z.copy(), phi=phi)
                if mbp.admissible(phi):
                    mbp.move(z, phi)          # raises SearchStop("admissible")
            return value

        simplex = np.vstack([z0, np.clip(z0 + step * _axes(q, rng), 0.0, 1.0)])
        for i in range(1, q + 1):                 # a vertex clipped onto z0 would make the simplex flat
            if np.allclose(simplex[i], z0):
                simplex[i] = np.clip(z0 - step * _axes(q, None)[i - 1], 0.0, 1.0)
        try:
            scipy.optimize.minimize(objective, z0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * q,
                                    options={"initial_simplex": simplex, "maxfev": iteration_evaluations,
                                             "xatol": min_step / 4, "fatol": 1e-9, "adaptive": q > 2})
        except SearchStop as stop:
            # the budget ran out inside an iteration: keep its best accepted trial (without this, a budget
            # smaller than one iteration, 40q trials, ended where it started whatever it had found)
            if stop.reason != "admissible" and best:
                mbp.start(best["z"], best["phi"])
                mbp.on_move(mbp.z, mbp.phi)
            raise
        if best:
            mbp.move(best["z"], best["phi"])
            step = max(step, 4 * float(np.max(np.abs(best["z"] - z0))), min_step)
        else:
            step /= 2
            if step < min_step:
                return "no success with steps down to min_step"


def rosenbrock_search(mbp: MovingBoundaries, step: float, min_step: float, rng=None):
    """The MBP with Rosenbrock's rotating-directions search; returns the stop reason."""
    q = mbp.z.size
    directions = _axes(q, rng)
    steps = np.full(q, float(step))
    moved, succeeded, failed = np.zeros(q), np.zeros(q, bool), np.zeros(q, bool)
    while True:
        for i in range(q):
            trial = np.clip(mbp.z + steps[i] * directions[i], 0.0, 1.0)
            success = False
            if not np.allclose(trial, mbp.z, rtol=0, atol=1e-15):
                _, success = mbp.trial(trial)
            if success:
                moved[i] += steps[i]
                steps[i] *= 3.0
                succeeded[i] = True
            else:
                steps[i] *= -0.5
                failed[i] = True
        if np.all(succeeded & failed):
            directions = _rotate(directions, moved)
            moved[:], succeeded[:], failed[:] = 0.0, False, False
            steps = np.sign(steps) * np.maximum(np.abs(steps), min_step)
        if np.max(np.abs(steps)) < min_step:
            return "no success with steps down to min_step"


def _rotate(directions, moved):
    """Rosenbrock's new directions: Gram–Schmidt of Aᵢ = Σ_{j≥i} moved_j dⱼ (old ones where degenerate)."""
    q = len(moved)
    A = np.array([np.sum(moved[i:, None] * directions[i:], axis=0) for i in range(q)])
    new = []
    for i in range(q):
        v = A[i] if np.linalg.norm(A[i]) > 1e-12 else directions[i]
        for b in new:
            v = v - (v @ b) * b
        norm = np.linalg.norm(v)
        if norm < 1e-10:
            v = directions[i]
            for b in new:
                v = v - (v @ b) * b
            norm = np.linalg.norm(v)
        new.append(v / norm)
    return np.array(new)
