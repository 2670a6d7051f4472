"""The glass-tube surrogate carries every property chapters 7–8 print (Tables 7.2, 8.1, 8.2, 8.3, §8.5)."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.casestudies import glasstube as gt
from lmirobust.casestudies.glasstube import make_surrogate, plant


def test_table_7_2_gains_and_signs():
    K = gt.static_gain(gt.process(1))
    np.testing.assert_allclose(K, [[-0.0229, -6.0477], [0.3112, -65.0]], rtol=1e-9)
    for m in gt.MEASURES:
        assert (np.sign(gt.static_gain(gt.process(m))) == [[-1, -1], [1, -1]]).all()


@pytest.mark.parametrize("measure", [1, 2, 3])
def test_table_8_2_condition_numbers(measure):
    assert round(gt.condition_number(gt.static_gain(gt.process(measure))), 3) == gt.TABLE_8_2_CONDITION[measure]


@pytest.mark.parametrize("measure", [1, 2, 3])
def test_table_8_1_nominal_orders_are_minimal(measure):
    G0 = gt.process(measure, delays=False)
    assert G0.nstates == {1: 12, 2: 12, 3: 8}[measure]
    assert control.minreal(G0, verbose=False).nstates == G0.nstates
    assert np.max(np.abs(np.linalg.eigvals(G0.A))) < 1


@pytest.mark.parametrize("measure", [1, 2, 3])
def test_table_8_3_delays_as_relative_degrees(measure):
    """Element (i, j) has its first nonzero Markov parameter at θᵢⱼ/T − 1 (the convention of 8.6–8.7)."""
    G = gt.process(measure)
    h = control.impulse_response(G, T=np.arange(40) * gt.SAMPLE_TIME).outputs
    theta = gt.TABLE_8_3_DELAYS[measure] / gt.SAMPLE_TIME
    for i in range(2):
        for j in range(2):
            first = int(np.argmax(np.abs(h[i, j]) > 1e-12 * np.abs(h[i, j]).max()))
            assert first == theta[i, j] - 1


def test_factorization_example_8_7():
    f = lr.delay_factorization(gt.process(3))
    assert f.prediction.tolist() == [[25, 12], [24, 11]]
    assert f.delays.tolist() == [25, 12]


@pytest.mark.parametrize("measure", [1, 2, 3])
def test_open_loop_overshoot_oscillation_and_coupling(measure):
    """Figs 8.1–8.4: decoupled steps (premultiplied by G(1)⁻¹) overshoot and show coupling."""
    G = gt.process(measure, delays=False)
    T = control.ss(G * control.ss([], [], [], np.linalg.inv(gt.static_gain(G)), G.dt))
    y = control.step_response(T, T=np.arange(0, 1200, gt.SAMPLE_TIME)).outputs
    assert y[0, 0].max() > 1.1 and y[1, 1].max() > 1.1                     # overshoot
    assert np.max(np.abs(y[1, 0])) > 1.0                                    # a WT demand moves OD transiently
    poles = np.linalg.eigvals(G.A)
    assert np.sum(np.abs(poles.imag) > 1e-3) >= 8                           # lightly damped pairs
    rga = gt.static_gain(G) * np.linalg.inv(gt.static_gain(G)).T
    assert 0.3 < rga[0, 0] < 0.7


@pytest.mark.parametrize("measure", [1, 3])
def test_open_loop_noise_levels(measure):
    H = gt.noise_model(measure)
    R = lr.gramians.stein_cholesky(np.asarray(H.A).T, np.asarray(H.B).T)
    var = np.sum((np.asarray(H.C) @ R.T) ** 2, axis=1) + np.sum(np.asarray(H.D) ** 2, axis=1)
    np.testing.assert_allclose(np.sqrt(var), [0.0058, 0.0508], rtol=1e-10)


@pytest.mark.parametrize("measure", [1, 2, 3])
def test_model_bank(measure):
    bank = gt.model_bank(measure)
    assert len(bank) >= 6
    K0 = gt.static_gain(gt.process(measure))
    for name, G in bank.items():
        assert np.max(np.abs(np.linalg.eigvals(G.A))) < 1
        K = gt.static_gain(G)
        assert (np.sign(K) == np.sign(K0)).all()
        ratio = K / K0
        if name != "p6":
            assert np.all(np.abs(ratio - 1) <= 0.05 + 1e-12)
    other = gt.static_gain(bank["p6"]) / K0                       # the 1992 operating point
    np.testing.assert_allclose(other[:, 0], 0.9)
    assert bank["p6"].nstates == gt.process(measure).nstates + 1    # OD one sample later


@pytest.mark.parametrize("measure", [1, 2, 3])
def test_uncertain_gains_sample_to_the_process_with_those_gains(measure, rng):
    G = plant.uncertain_process(measure)
    assert G.repetitions == {"k_wt_mp": 1, "k_wt_ds": 1, "k_od_mp": 1, "k_od_ds": 1}    # one channel per gain
    assert G.M.nstates == gt.process(measure).nstates
    base = np.array(plant.element_parameters(measure)["gain"])
    bank_gains = [gt.static_gain(gt.process(measure, name)) for name in ("p1", "p2", "p3", "p4", "p5")]
    assert all(np.all(np.abs(K / gt.static_gain(gt.process(measure)) - 1) <= 0.05 + 1e-12) for K in bank_gains)
    for d in [np.zeros(4), np.ones(4), -np.ones(4), *rng.uniform(-3, 3, (4, 4))]:   # inside and beyond the box
        gains = base + 0.05 * np.abs(base) * d.reshape(2, 2)            # δ = ±1: each gain ±5 %
        values = dict(zip([f"k_{o}_{i}" for o in ("wt", "od") for i in ("mp", "ds")], gains.ravel()))
        sampled, direct = G.sample(values=values), gt.process(measure, gains=gains)
        for theta in [0.0, 1e-3, *rng.uniform(0, np.pi, 6)]:
            z = np.exp(1j * theta)
            a, b = np.asarray(sampled(z)), np.asarray(direct(z))
            assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max()


def _leaves(data, path=()):
    """``(path, value)`` of every leaf of a JSON structure."""
    if isinstance(data, dict):
        for key in sorted(data):
            yield from _leaves(data[key], path + (key,))
    elif isinstance(data, list):
        for k, item in enumerate(data):
            yield from _leaves(item, path + (k,))
    else:
        yield path, data


def test_stored_surrogate_is_what_the_script_writes():
    """The same structure and strings, numbers to 1e-9 (another machine's BLAS differs in the last digit)."""
    import json

    stored = list(_leaves(json.loads(plant.DATA.read_text())))
    written = list(_leaves(json.loads(json.dumps(make_surrogate.surrogate()))))
    assert [p for p, _ in stored] == [p for p, _ in written]
    for (path, a), (_, b) in zip(stored, written):
        if isinstance(a, float) or isinstance(b, float):
            assert b == pytest.approx(a, rel=1e-9, abs=1e-12), path
        else:
            assert a == b, path


def test_bad_measure():
    with pytest.raises(lr.InvalidOptionError, match="measure"):
        gt.process(4)
