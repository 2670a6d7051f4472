"""Coordinate and scaling changes before a solve (apply/invert pairs): exact, and the controller maps back."""

import control
import numpy as np

import lmirobust as lr
from lmirobust._coordinates import Chain, StateSimilarity, preconditioning
from conftest import random_stable


def _plant(rng):
    P = random_stable(rng, 5, 3, 3)
    return lr.GeneralizedPlant(P, 1, 1)


def _response(sys, z):
    return np.atleast_2d(sys(z))


def test_a_controller_of_the_moved_plant_mapped_back_closes_the_same_loop(rng):
    gp = _plant(rng)
    Q, _ = np.linalg.qr(rng.standard_normal((5, 5)))
    T = Q @ np.diag(np.logspace(0, 3, 5))                      # condition 1e3
    chain = Chain((StateSimilarity(T, np.linalg.inv(T)), preconditioning(gp)))
    moved = chain.apply(gp)
    K_moved = control.ss(np.array([[0.3]]), np.array([[0.5]]), np.array([[0.7]]), np.array([[0.1]]), gp.dt)
    K = chain.invert(K_moved)
    for z in (np.exp(0.4j), np.exp(2.5j), 1.7):
        np.testing.assert_allclose(_response(lr.lft(gp, K), z), _response(lr.lft(moved, K_moved), z), rtol=1e-9)


def test_synthesis_in_given_coordinates_equals_the_riccati_result_on_a_scaled_plant(rng):
    gp = _plant(rng)
    scaled = preconditioning(gp).apply(gp)
    a = lr.hinf_syn(gp, method="riccati", check=False)
    b = lr.hinf_syn(scaled, method="riccati", check=False)
    assert abs(a.gamma_opt - b.gamma_opt) <= 1e-6 * a.gamma_opt
