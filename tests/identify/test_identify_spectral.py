"""estimate_modes on long general-input records (the cross-spectral
start), clipping under noise, and the residual-based noise level of a
frequency response.

Seeded records of a printer axis seen by an accelerometer (41.3 Hz zeta
0.071, 63.8 Hz zeta 0.105) driven by a commanded 10-120 Hz chirp; the
truth is the simulated plant's modes.
"""

import re
import warnings

import control as ct
import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.identify import _data, _estimators, estimate_modes

AXIS_WN = 2 * np.pi * np.array([41.3, 63.8])
AXIS_ZETA = np.array([0.071, 0.105])


def _axis_plant():
    s = ct.tf("s")
    g = sum(ct.tf([w ** 2], [1.0, 2 * z * w, w ** 2])
            for w, z in zip(AXIS_WN, AXIS_ZETA))
    return ct.ss(s * s * g)                  # acceleration per commanded m


def _chirp(n, fs=3200.0, f1=120.0):
    t = np.arange(n) / fs
    return t, 1e-3 * scipy.signal.chirp(t, 10.0, t[-1], f1)


def _chirp_record(seed, n=19200, noise=0.02):
    t, u = _chirp(n)
    y = ct.forced_response(_axis_plant(), t, u).outputs
    y = y + noise * np.std(y) * np.random.default_rng(seed).standard_normal(n)
    return t, y, u


def _covered(modes):
    return np.array([[m.wn_interval[0] < w < m.wn_interval[1],
                      m.zeta_interval[0] < z < m.zeta_interval[1]]
                     for m, w, z in zip(modes, AXIS_WN, AXIS_ZETA)])


# -- the cross-spectral start ----------------------------------------------------
def test_long_chirp_record_starts_from_its_cross_spectrum(monkeypatch):
    """The same fit as from the ARX start (the same minimum), truth inside
    the intervals."""
    t, y, u = _chirp_record(0)
    modes = estimate_modes((t, y, u))
    assert modes.method == "cross-spectrum + NLS"
    assert len(modes) == 2 and _covered(modes).all()
    monkeypatch.setattr(_estimators, "_SPECTRAL_ABOVE", 10 ** 9)
    ref = estimate_modes((t, y, u))
    assert ref.method == "ARX + NLS"
    np.testing.assert_allclose(modes.wn, ref.wn, rtol=1e-6)
    np.testing.assert_allclose(modes.zeta, ref.zeta, rtol=1e-5)
    for m, r in zip(modes, ref):
        np.testing.assert_allclose(m.wn_interval, r.wn_interval, rtol=1e-5)
    # The fitted model simulated with the input reproduces the clean record.
    clean = ct.forced_response(_axis_plant(), t, u).outputs
    fitted = ct.forced_response(modes.model, t, u).outputs + modes.offset
    assert np.std(fitted - clean) < 0.005 * np.std(clean)


def test_noise_chirp_record_has_no_mode():
    t, u = _chirp(19200)
    for seed in range(3):
        y = np.random.default_rng(seed).standard_normal(t.size)
        modes = estimate_modes((t, y, u))
        assert len(modes) == 0, (seed, modes)
        assert modes.reason


def test_mode_outside_the_input_band_is_not_reported():
    """A disturbance at 300 Hz, where the 10-120 Hz chirp has no energy,
    is not a mode of the plant."""
    t, y, u = _chirp_record(1)
    y = y + 0.5 * np.std(y) * np.sin(2 * np.pi * 300.0 * t)
    modes = estimate_modes((t, y, u))
    assert len(modes) == 2
    np.testing.assert_allclose(modes.wn, AXIS_WN, rtol=0.01)


def test_input_frf_band_is_where_the_input_has_energy():
    t, u = _chirp(32000)
    y = ct.forced_response(_axis_plant(), t, u).outputs
    w, h = _estimators._input_frf(y, u, t[1] - t[0])
    assert w[0] > 2 * np.pi * 8 and w[-1] < 2 * np.pi * 130
    # H1 of a noise-free record is the plant's frequency response away
    # from the band's edges (Welch's window smooths the peaks a little).
    inside = (w > 2 * np.pi * 20) & (w < 2 * np.pi * 100)
    resp = ct.frequency_response(_axis_plant(), w[inside])
    # (.complex is python-control 0.10.2+)
    truth = np.squeeze(resp.magnitude * np.exp(1j * resp.phase))
    assert np.max(np.abs(h[inside] / truth - 1)) < 0.2


def test_polish_budget_bounds_the_simulated_samples():
    assert _estimators._polish_budget(19200) == 156
    assert _estimators._polish_budget(10 ** 6) == 12
    assert _estimators._polish_budget(100) == 200


@pytest.mark.slow
def test_chirp_coverage_and_noise_records_over_seeds():
    """20 chirp records: the truth inside each 95 % interval in >= 85 %;
    20 noise records: no mode in >= 95 %."""
    hits = np.array([_covered(estimate_modes(_chirp_record(300 + s)))
                     for s in range(20)])
    assert np.all(hits.sum(axis=0) >= 17), hits.sum(axis=0)
    t, u = _chirp(19200)
    empty = sum(len(estimate_modes((t, np.random.default_rng(400 + s)
                                    .standard_normal(t.size), u))) == 0
                for s in range(20))
    assert empty >= 19


# -- clipping under noise -------------------------------------------------------
def _one_mode_step(n=2000, dt=0.01):
    plant = ct.tf([4.0], [1.0, 0.08, 4.0])       # wn = 2, zeta = 0.02
    t = np.arange(n) * dt
    return t, ct.step_response(plant, t).outputs


def _clip_warnings(t, y, u):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            estimate_modes((t, y, u))
        except ValueError:
            pass
    return [w for w in caught if "clipped" in str(w.message)]


@pytest.mark.parametrize("level", [0.002, 0.01, 0.03])
def test_clipped_then_noisy_record_warns(level):
    t, y = _one_mode_step()
    rng = np.random.default_rng(5)
    y = np.minimum(y, 1.5) + level * np.std(y) * rng.standard_normal(t.size)
    caught = _clip_warnings(t, y, np.ones_like(t))
    assert len(caught) == 1
    assert issubclass(caught[0].category, cs.exceptions.ShaperWarning)
    found = re.search(r"at the maximum ([0-9.]+) within", str(caught[0].message))
    assert abs(float(found.group(1)) - 1.5) < 3 * level * np.std(y)


def test_unclipped_records_do_not_warn():
    t, y = _one_mode_step()
    rng = np.random.default_rng(6)
    assert not _clip_warnings(t, y + 0.01 * np.std(y) * rng.standard_normal(
        t.size), np.ones_like(t))
    # A lightly damped free decay: many peaks at nearly one level, each a
    # parabola, not a plateau.
    t = np.arange(4000) * 0.005
    for seed in range(4):
        y = np.exp(-0.001 * t) * np.cos(7 * t) + 0.01 * np.random.default_rng(
            seed).standard_normal(t.size)
        assert not _clip_warnings(t, y, np.zeros_like(t))
    # Noise about a constant after a step (no resonance).
    y = 1 + 0.02 * np.random.default_rng(7).standard_normal(t.size)
    assert not _clip_warnings(t, y, np.ones_like(t))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6), min_size=3, max_size=300))
def test_noisy_clipping_check_never_raises(values):
    y = np.array(values)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _data._check_noisy_clipping(y)


# -- the noise level of a frequency response from residuals --------------------
def test_variance_fit_reads_additive_and_relative_parts():
    mag = np.abs(1.0 / (1.0 + 1j * np.linspace(0.5, 12.0, 2000)))
    rng = np.random.default_rng(0)
    e = np.abs(rng.standard_normal(mag.size)
               + 1j * rng.standard_normal(mag.size)) / np.sqrt(2)
    for a, b in ((0.01, 0.0), (0.0, 0.02), (0.005, 0.02)):
        level = _estimators._variance_fit(
            e * np.sqrt(a ** 2 + b ** 2 * mag ** 2), mag)
        truth = np.sqrt(a ** 2 + b ** 2 * mag ** 2)
        np.testing.assert_allclose(level, truth, rtol=0.15)


# -- modes outside the input's band (the ARX start of shorter records) -----------
def test_short_chirp_record_reports_only_modes_in_the_input_band():
    """A 10-30 Hz chirp on a plant with modes at 20 Hz and 63.8 Hz: the
    63.8 Hz mode, where the input's spectrum has no energy, is not
    reported (it rings only from the chirp's start)."""
    wn = 2 * np.pi * np.array([20.0, 63.8])
    plant = ct.ss(sum(ct.tf([w ** 2], [1.0, 2 * 0.05 * w, w ** 2])
                      for w in wn))
    t, u = _chirp(8000, f1=30.0)
    y = ct.forced_response(plant, t, u).outputs
    y = y + 0.01 * np.std(y) * np.random.default_rng(3).standard_normal(t.size)
    modes = estimate_modes((t, y, u))
    assert modes.method == "ARX + NLS"
    assert len(modes) == 1
    np.testing.assert_allclose(modes.wn, wn[:1], rtol=0.01)


def test_excited_reads_the_input_band():
    t, u = _chirp(8000, f1=30.0)
    inside = _estimators._excited(u, t[1] - t[0],
                                  2 * np.pi * np.array([20.0, 63.8, 400.0]))
    assert inside.tolist() == [True, False, False]
    # A broadband input excites every frequency of its band.
    noise = np.random.default_rng(0).standard_normal(8000)
    assert _estimators._excited(noise, t[1] - t[0],
                                2 * np.pi * np.array([5.0, 500.0])).all()


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 1e8), st.floats(0, 1e8)),
                min_size=12, max_size=200))
def test_variance_fit_is_finite_and_positive(pairs):
    resid, mag = np.array(pairs).T
    level = _estimators._variance_fit(resid, mag)
    if level is None:                 # no noise to read: weights kept
        assert np.count_nonzero(resid) < resid.size
        return
    assert level.shape == mag.shape
    assert np.all(np.isfinite(level)) and np.all(level >= 0)
