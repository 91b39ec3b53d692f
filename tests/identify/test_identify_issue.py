"""estimate_modes against known truth: no mode from noise, copies and
pickles, bounded inputs, and the damping intervals carried into design.

Seeded records of one- and two-mode plants; the truth is the simulated
plant's modes.
"""

import copy
import pickle

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.identify import ModeEstimates, estimate_modes


def _step_noise(seed, n=4000, dt=0.005, level=0.02):
    t = np.arange(n) * dt
    y = 1 + level * np.random.default_rng(seed).standard_normal(n)
    return t, y, np.ones(n)


def _lowpass_noise(seed, n=4000, dt=0.005):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    sys = ct.c2d(ct.tf([20.0], [1.0, 20.0]), dt)
    y = ct.forced_response(sys, t, rng.standard_normal(n)).outputs
    return t, y, None


def _one_mode_step(seed, n=2000, dt=0.01, scale=1.0, noise=0.01):
    plant = ct.tf([4.0], [1.0, 0.08, 4.0])       # wn = 2, zeta = 0.02
    t = np.arange(n) * dt
    y = ct.step_response(plant, t).outputs
    y = y + noise * np.std(y) * np.random.default_rng(seed).standard_normal(n)
    return t, scale * y, scale * np.ones(n)


# -- zero modes ------------------------------------------------------------
def test_noise_step_record_has_no_mode():
    """The issue's record: MDL without a mode is the least."""
    t = np.arange(4000) / 200
    y = 1 + 0.02 * np.random.default_rng(0).standard_normal(4000)
    modes = estimate_modes(ct.TimeResponseData(t, y, inputs=np.ones_like(t),
                                               issiso=True))
    assert len(modes) == 0
    assert "without a mode" in modes.reason
    assert modes.criterion_values[0] == min(modes.criterion_values.values())
    assert modes.model.nstates == 0
    # The empty model is the constant: its step response is the mean.
    assert abs(modes.offset - y.mean()) < 1e-12


@pytest.mark.parametrize("seed", range(6))
def test_noise_only_records_give_no_mode(seed):
    for record in (_step_noise(seed), _lowpass_noise(seed)):
        t, y, u = record
        data = (t, y) if u is None else (t, y, u)
        modes = estimate_modes(data)
        assert len(modes) == 0, (seed, modes)
        assert modes.reason


@pytest.mark.slow
def test_noise_only_records_give_no_mode_95_percent():
    hits = 0
    seeds = range(20)
    for seed in seeds:
        for t, y, u in (_step_noise(100 + seed), _lowpass_noise(100 + seed)):
            data = (t, y) if u is None else (t, y, u)
            hits += len(estimate_modes(data)) == 0
    assert hits >= 0.95 * 2 * len(seeds)


def test_mode_found_when_present():
    t, y, u = _one_mode_step(0)
    modes = estimate_modes((t, y, u))
    assert len(modes) == 1
    assert modes.reason is None
    assert 0 in modes.criterion_values
    assert modes.criterion_values[1] < modes.criterion_values[0]


def test_flat_psd_has_no_mode():
    w = np.linspace(0.1, 100.0, 500)
    rng = np.random.default_rng(3)
    psd = np.exp(0.3 * rng.standard_normal(w.size))   # white, scattered
    modes = estimate_modes((w, psd), kind="psd")
    assert len(modes) == 0 and "no" in modes.reason


# -- copies and pickles ----------------------------------------------------
def test_mode_estimates_pickle_and_compare():
    t, y, u = _one_mode_step(1)
    modes = estimate_modes((t, y, u))
    for copied in (pickle.loads(pickle.dumps(modes)), copy.deepcopy(modes),
                   copy.copy(modes)):
        assert isinstance(copied, ModeEstimates)
        assert copied == modes and not copied != modes
        assert hash(copied) == hash(modes)
        assert copied[0] == modes[0]
        np.testing.assert_array_equal(copied.model.A, modes.model.A)
        np.testing.assert_array_equal(copied.model.C, modes.model.C)
        assert copied.model.name == modes.model.name
        assert copied.criterion_values == modes.criterion_values
    empty = estimate_modes(_step_noise(0))
    assert pickle.loads(pickle.dumps(empty)) == empty
    assert empty != modes


def test_mode_estimate_with_nan_intervals_equals_its_copy():
    mode = cs.ModeEstimate(wn=2.0, zeta=0.02, residue=complex("nan+nanj"),
                           amplitude=1.0, wn_interval=(np.nan, np.nan),
                           zeta_interval=(np.nan, np.nan), wn_std=np.nan,
                           zeta_std=np.nan)
    back = pickle.loads(pickle.dumps(mode))
    assert back == mode and hash(back) == hash(mode)
    assert mode != cs.ModeEstimate(**{**mode.__dict__, "wn": 2.1})


def test_estimates_differ_when_model_differs():
    t, y, u = _one_mode_step(2)
    a = estimate_modes((t, y, u))
    b = ModeEstimates(list(a), model=ct.ss([[-1.0]], [[1.0]], [[1.0]], 0),
                      method=a.method, order=a.order, criterion=a.criterion,
                      data_kind=a.data_kind, confidence=a.confidence,
                      offset=a.offset, residual_std=a.residual_std,
                      criterion_values=a.criterion_values)
    assert a != b
    assert a == tuple(a)          # against a plain tuple: the modes only


# -- intervals carried into design -------------------------------------------
def test_damping_intervals_used_by_default():
    t, y, u = _one_mode_step(3)
    modes = estimate_modes((t, y, u))
    plant = cs.uncertain_plant_from_modes(modes)
    assert plant.names == ("wn0", "zeta0")
    lo, hi = modes[0].zeta_interval
    assert plant.lower[1] == pytest.approx(lo)
    assert plant.upper[1] == pytest.approx(hi)
    result = cs.si_from_modes(modes)
    assert result.bounds["zeta_uncertain"] is True
    assert result.modes[0].zeta_interval == pytest.approx((lo, hi))
    fixed = cs.si_from_modes(modes, zeta_uncertain=False)
    assert fixed.bounds["zeta_uncertain"] is False


# -- property: hostile records never give a mode from a constant ------------
@settings(max_examples=25, deadline=None)
@given(level=st.floats(-1e12, 1e12, allow_nan=False),
       n=st.integers(20, 400), dt=st.floats(1e-6, 10.0))
def test_constant_record_property(level, n, dt):
    t = np.arange(n) * dt
    y = np.full(n, level)
    try:
        modes = estimate_modes((t, y, np.ones(n)))
    except ValueError as err:
        assert "data" in str(err) or "outputs" in str(err) or \
            "timepts" in str(err)
        return
    assert len(modes) == 0 and modes.reason
