"""estimate_modes: modes with confidence intervals from simulated measurements.

The "measurements" are python-control simulations of a two-mode plant
(wn = 2 and 7 rad/s, zeta = 0.02 and 0.05) with seeded sensor noise; the
estimates are checked against the true modes and the analytic residues.
"""

import dataclasses

import control as ct
import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import control_shapers as cs
from control_shapers.exceptions import ConvergenceWarning
from control_shapers.identify import ModeEstimate, ModeEstimates, estimate_modes
from control_shapers.identify import _fit as fit


def cplx(resp):
    """The complex response (``.complex`` is python-control 0.10.2+)."""
    return np.squeeze(resp.magnitude * np.exp(1j * resp.phase))


WN = np.array([2.0, 7.0])
ZETA = np.array([0.02, 0.05])
GAINS = np.array([1.0, 0.5])          # static gains of the two modes


def two_mode_plant():
    terms = [ct.tf([g * w ** 2], [1.0, 2 * z * w, w ** 2])
             for w, z, g in zip(WN, ZETA, GAINS)]
    return ct.ss(terms[0] + terms[1])


PLANT = two_mode_plant()
POLES = WN * (-ZETA + 1j * np.sqrt(1 - ZETA ** 2))
# Residue of g wn**2 / (s**2 + 2 zeta wn s + wn**2) at its upper pole.
RESIDUES = GAINS * WN ** 2 / (2j * POLES.imag)


def noisy_step(seed, t_end=20.0, dt=0.025, noise=0.01):
    t = np.arange(0.0, t_end, dt)
    y = ct.step_response(PLANT, t).outputs
    rng = np.random.default_rng(seed)
    return t, y + noise * np.std(y) * rng.standard_normal(t.size)


def noisy_frd(seed, omega=None, noise=0.01, additive=False):
    """Measured response with complex noise, `noise` relative to |H| at
    each frequency (or to the rms of |H| if `additive`)."""
    omega = np.linspace(0.5, 12.0, 300) if omega is None else omega
    h = cplx(ct.frequency_response(PLANT, omega))
    rng = np.random.default_rng(seed)
    e = (rng.standard_normal(omega.size)
         + 1j * rng.standard_normal(omega.size)) / np.sqrt(2)
    scale = np.sqrt(np.mean(np.abs(h) ** 2)) if additive else h
    return ct.frd(h + noise * scale * e, omega, name="measured")


def check_accuracy(modes, wn_rtol=0.01, zeta_rtol=0.2):
    assert len(modes) == 2
    assert_allclose(modes.wn, WN, rtol=wn_rtol)
    assert_allclose(modes.zeta, ZETA, rtol=zeta_rtol)


def covered(modes):
    return np.array([[m.wn_interval[0] < w < m.wn_interval[1],
                      m.zeta_interval[0] < z < m.zeta_interval[1]]
                     for m, w, z in zip(modes, WN, ZETA)])


# -- acceptance: accuracy ----------------------------------------------------
def test_step_response_one_percent_noise():
    t, y = noisy_step(0)
    modes = estimate_modes((t, y, np.ones_like(t)))
    check_accuracy(modes)
    assert covered(modes).all()
    assert modes.data_kind == "time" and modes.criterion == "MDL"
    assert modes.order == 4 and isinstance(modes.model, ct.StateSpace)
    assert modes.confidence == 0.95
    # The final value is the plant's static gain.
    assert_allclose(modes.offset, GAINS.sum(), rtol=1e-3)


def test_frequency_response_one_percent_noise():
    modes = estimate_modes(noisy_frd(0))
    check_accuracy(modes)
    assert covered(modes).all()
    assert modes.data_kind == "frequency"
    assert_allclose([m.residue for m in modes], RESIDUES, rtol=0.02)


def test_time_response_data_and_model_reproduces_record():
    t = np.arange(0.0, 20.0, 0.025)
    resp = ct.step_response(PLANT, t)
    modes = estimate_modes(resp)
    assert_allclose(modes.wn, WN, rtol=1e-6)
    assert_allclose(modes.zeta, ZETA, rtol=1e-5)
    assert_allclose([m.residue for m in modes], RESIDUES, rtol=1e-5)
    # The fitted model's step response is the record.
    fitted = ct.step_response(modes.model, t).outputs
    assert_allclose(fitted, resp.outputs, atol=1e-6)
    # A step of height 2 applied at t = 1 s gives the same residues.
    u = np.where(t >= 1.0, 2.0, 0.0)
    y = ct.forced_response(ct.sample_system(PLANT, 0.025, "zoh"), t, u).outputs
    late = estimate_modes(ct.TimeResponseData(t, y, inputs=u, issiso=True))
    assert_allclose([m.residue for m in late], RESIDUES, rtol=1e-5)


def test_impulse_and_free_decay():
    t = np.arange(0.0, 20.0, 0.025)
    modes = estimate_modes(ct.impulse_response(PLANT, t))
    assert_allclose(modes.wn, WN, rtol=1e-6)
    assert_allclose([m.residue for m in modes], RESIDUES, rtol=1e-5)
    # Peak gain of each mode's term: about g / (2 zeta) at resonance.
    assert_allclose([m.amplitude for m in modes], GAINS / (2 * ZETA),
                    rtol=0.06)
    free = ct.initial_response(PLANT, t, [1.0, 0.0, 0.5, 0.0])
    modes = estimate_modes(free)
    assert_allclose(modes.wn, WN, rtol=1e-6)
    assert_allclose(modes.zeta, ZETA, rtol=1e-5)
    # Zero input given explicitly: the same free-decay fit.
    again = estimate_modes((t, free.outputs, np.zeros_like(t)))
    assert_allclose(again.wn, modes.wn, rtol=1e-12)


def test_model_frequency_response_matches_plant():
    modes = estimate_modes(noisy_frd(1, noise=1e-6))
    omega = np.linspace(0.5, 12, 50)
    assert_allclose(cplx(ct.frequency_response(modes.model, omega)),
                    cplx(ct.frequency_response(PLANT, omega)), rtol=1e-4)


def test_quantised_noisy_step():
    t, y = noisy_step(3)
    lsb = 0.002 * np.ptp(y)                   # a 9-bit sensor over the swing
    yq = lsb * np.round(y / lsb)
    modes = estimate_modes((t, yq, np.ones_like(t)))
    check_accuracy(modes)
    assert covered(modes).all()


def test_uniform_weighting_and_num_modes():
    data = noisy_frd(2, additive=True)
    modes = estimate_modes(data, weighting="uniform", num_modes=1)
    assert len(modes) == 1
    assert_allclose(modes[0].wn, WN[0], rtol=0.01)   # the loudest mode
    modes = estimate_modes(data, weighting="uniform")
    check_accuracy(modes)
    assert covered(modes).all()


# -- acceptance: coverage of the 95 % intervals -----------------------------
@pytest.mark.slow
def test_coverage_step():
    hits = np.array([covered(estimate_modes((t, y, np.ones_like(t)),
                                            num_modes=2))
                     for t, y in (noisy_step(100 + s, t_end=15.0)
                                  for s in range(100))])
    # True wn (and zeta) inside the interval in >= 90 of 100 trials.
    assert np.all(hits.sum(axis=0) >= 90), hits.sum(axis=0)


@pytest.mark.slow
def test_coverage_frequency_response():
    omega = np.linspace(0.5, 12.0, 200)
    hits = np.array([covered(estimate_modes(noisy_frd(200 + s, omega),
                                            num_modes=2))
                     for s in range(100)])
    assert np.all(hits.sum(axis=0) >= 90), hits.sum(axis=0)


# -- power spectrum ------------------------------------------------------------
def welch_psd(seed, dt=0.1, n=40000, nperseg=8192):
    rng = np.random.default_rng(seed)
    disc = ct.sample_system(PLANT, dt, "zoh")
    y = ct.forced_response(disc, np.arange(n) * dt,
                           rng.standard_normal(n)).outputs
    return scipy.signal.welch(y, fs=1 / dt, nperseg=nperseg)


def test_psd_half_power_and_fit():
    f, psd = welch_psd(0)
    modes = estimate_modes((f, psd), kind="psd", frequency_unit="Hz")
    assert modes.data_kind == "psd" and modes.criterion == "prominence"
    assert len(modes) == 2
    assert_allclose(modes.wn, WN, rtol=0.02)
    assert_allclose(modes.zeta, ZETA, rtol=0.4)
    assert covered(modes)[:, 0].all()
    assert np.all(np.isnan([m.residue for m in modes]))
    # The same spectrum per rad/s, at rad/s: the same modes.
    in_rad = estimate_modes((2 * np.pi * f, psd / (2 * np.pi)), kind="psd")
    assert_allclose(in_rad.wn, modes.wn, rtol=1e-6)
    assert_allclose(in_rad.zeta, modes.zeta, rtol=1e-5)


@pytest.mark.slow
def test_psd_coverage():
    """Welch spectra: the 95 % intervals of wn hold the truth in >= 80 %
    of 30 trials (the covariance of a log-spectrum fit is approximate)."""
    hits = []
    for seed in range(100, 130):
        f, psd = welch_psd(seed)
        modes = estimate_modes((f, psd), kind="psd", frequency_unit="Hz",
                               num_modes=2)
        hits.append(covered(modes)[:, 0] if len(modes) == 2 else [False] * 2)
    assert np.all(np.sum(hits, axis=0) >= 24), np.sum(hits, axis=0)


# -- result objects ------------------------------------------------------------
def test_mode_estimate_object():
    modes = estimate_modes(noisy_frd(4))
    assert isinstance(modes, ModeEstimates) and isinstance(modes, tuple)
    assert list(modes.wn) == sorted(modes.wn)
    m = modes[0]
    assert isinstance(m, ModeEstimate)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.wn = 3.0
    assert_allclose(m.pole, m.wn * (-m.zeta + 1j * np.sqrt(1 - m.zeta ** 2)))
    assert_allclose(m.wd, abs(m.pole.imag))
    assert "rad/s" in repr(m) and "95%" in repr(m)
    assert "2 mode(s)" in repr(modes)
    lo, hi = m.zeta_interval
    assert 0 < lo < m.zeta < hi < 1


def test_confidence_level_scales_intervals():
    data = noisy_frd(5)
    narrow = estimate_modes(data, confidence=0.5)
    wide = estimate_modes(data, confidence=0.99)
    for a, b in zip(narrow, wide):
        assert a.confidence == 0.5 and b.confidence == 0.99
        assert b.wn_interval[0] < a.wn_interval[0] < a.wn_interval[1] \
            < b.wn_interval[1]
        ratio = (b.wn_interval[1] - b.wn_interval[0]) / \
            (a.wn_interval[1] - a.wn_interval[0])
        assert_allclose(ratio, 2.5758293 / 0.6744898, rtol=1e-6)


@settings(deadline=None, max_examples=20)
@given(wn=st.floats(0.5, 20.0), zeta=st.floats(0.005, 0.15),
       seed=st.integers(0, 2 ** 16))
def test_single_mode_free_decay_property(wn, zeta, seed):
    """Any lightly damped mode sampled 20+ times per period over 8
    periods is found within 1 % and its intervals hold the estimate."""
    dt = 2 * np.pi / wn / 25
    t = np.arange(0, 8 * 2 * np.pi / wn, dt)
    wd = wn * np.sqrt(1 - zeta ** 2)
    y = np.exp(-zeta * wn * t) * np.cos(wd * t + 0.3)
    y = y + 0.005 * np.random.default_rng(seed).standard_normal(t.size)
    modes = estimate_modes((t, y))
    assert len(modes) == 1
    m = modes[0]
    assert_allclose(m.wn, wn, rtol=0.01)
    assert m.wn_interval[0] <= m.wn <= m.wn_interval[1]
    assert 0 < m.zeta_interval[0] <= m.zeta <= m.zeta_interval[1] < 1


# -- from estimate to design ---------------------------------------------------
def test_shaper_on_estimate_holds_on_true_plant():
    t, y = noisy_step(7)
    modes = estimate_modes((t, y, np.ones_like(t)))
    vtol = 0.05
    shaper = None
    for m in modes:
        si = cs.SI(m.wn_interval, m.zeta_interval, vtol=vtol)
        shaper = si if shaper is None else shaper * si
    for w, z in zip(WN, ZETA):
        assert shaper.residual_vibration(w, z) <= vtol


# -- bad data ----------------------------------------------------------------
def test_nan_and_inf():
    t, y = noisy_step(0)
    y[10] = np.nan
    with pytest.raises(ValueError, match="outputs contains NaN"):
        estimate_modes((t, y, np.ones_like(t)))
    t, y = noisy_step(0)
    with pytest.raises(ValueError, match="inputs contains NaN or inf"):
        estimate_modes((t, y, np.full_like(t, np.inf)))
    data = noisy_frd(0)
    h = cplx(data).copy()
    h[3] = np.nan
    with pytest.raises(ValueError, match="frequency response contains NaN"):
        estimate_modes(ct.frd(h, data.omega))
    f, psd = welch_psd(0, n=4000, nperseg=1024)
    psd[5] = np.inf
    with pytest.raises(ValueError, match="psd.*NaN or inf"):
        estimate_modes((f, psd), kind="psd")


def test_non_uniform_and_non_increasing_time():
    t, y = noisy_step(0)
    t2 = t.copy()
    t2[100:] += 0.01
    with pytest.raises(ValueError, match="timepts must be a uniform grid"):
        estimate_modes((t2, y, np.ones_like(t)))
    with pytest.raises(ValueError, match="timepts must be strictly increasing"):
        estimate_modes((t[::-1], y, np.ones_like(t)))


def test_mismatched_lengths():
    t, y = noisy_step(0)
    with pytest.raises(ct.ControlDimension, match="outputs has .* timepts"):
        estimate_modes((t, y[:-1]))
    with pytest.raises(ct.ControlDimension, match="inputs has"):
        estimate_modes((t, y, np.ones(5)))
    f, psd = welch_psd(0, n=4000, nperseg=1024)
    with pytest.raises(ct.ControlDimension, match="psd has"):
        estimate_modes((f, psd[:-1]), kind="psd")


def test_mimo_data():
    mimo = ct.rss(4, 2, 2, strictly_proper=True)
    with pytest.raises(ct.ControlMIMONotImplemented, match="single-input"):
        estimate_modes(ct.step_response(mimo, np.linspace(0, 10, 200)))
    with pytest.raises(ct.ControlMIMONotImplemented, match="single-input"):
        estimate_modes(ct.frequency_response(mimo, np.linspace(1, 5, 50)))
    t = np.linspace(0, 10, 200)
    with pytest.raises(ct.ControlMIMONotImplemented, match="outputs"):
        estimate_modes((t, np.zeros((2, 200))))


def test_clipping():
    t = np.arange(0.0, 20.0, 0.025)
    y = np.clip(ct.step_response(PLANT, t).outputs, None, 1.8)
    with pytest.raises(ValueError, match="outputs look clipped"):
        estimate_modes((t, y, np.ones_like(t)))
    # A quiet start (rest before the test) is not clipping.
    u = np.where(t >= 2.0, 1.0, 0.0)
    y = ct.forced_response(ct.sample_system(PLANT, 0.025, "zoh"), t, u).outputs
    assert len(estimate_modes((t, y, u))) == 2


def test_record_too_short():
    t = np.arange(0.0, 4.0, 0.025)          # < 2 periods of the 2 rad/s mode
    y = ct.step_response(PLANT, t).outputs
    with pytest.raises(ValueError, match="shorter than 2 periods"):
        estimate_modes((t, y, np.ones_like(t)))


def test_aliasing_near_nyquist():
    t = np.arange(0.0, 40.0, 0.42)          # Nyquist 7.48 rad/s
    y = ct.step_response(PLANT, t).outputs
    with pytest.raises(ValueError, match="Nyquist.*aliasing"):
        estimate_modes((t, y, np.ones_like(t)))


def test_frequency_grid_too_coarse():
    # Spacing 0.4 rad/s: no frequency in [1.96, 2.04], the 2 rad/s
    # mode's half-power band; the fit cannot see the peak.
    omega = np.linspace(0.5, 12.0, 30)
    with pytest.raises(ValueError, match="lies in the mode's half-power band"):
        estimate_modes(noisy_frd(0, omega))
    # With one frequency in the band the rational fit resolves the mode.
    modes = estimate_modes(noisy_frd(0, np.linspace(0.5, 12.0, 40)))
    check_accuracy(modes)


def test_no_mode_found():
    t = np.arange(0.0, 20.0, 0.025)
    y = ct.step_response(ct.tf([1.0], [1.0, 1.0]), t).outputs
    # Zero modes is an answer: an empty result that says why.
    modes = estimate_modes((t, y, np.ones_like(t)))
    assert len(modes) == 0 and modes.order == 0
    assert "no lightly damped mode" in modes.reason or \
        "without a mode" in modes.reason
    assert modes.model.nstates == 0
    with pytest.raises(ValueError, match="num_modes=50 but only"):
        estimate_modes(noisy_frd(0), num_modes=50)


def random_steps(seed, t):
    """A staircase of random levels held 0.2 s (8 samples of 25 ms)."""
    levels = np.random.default_rng(seed).standard_normal(t.size // 8 + 1)
    return np.repeat(levels, 8)[:t.size]


def test_general_input_arx():
    t = np.arange(0.0, 30.0, 0.025)
    u = random_steps(0, t)
    y = ct.forced_response(PLANT, t, u).outputs
    y = y + 0.01 * np.std(y) * np.random.default_rng(1).standard_normal(t.size)
    modes = estimate_modes((t, y, u))
    assert modes.method == "ARX + NLS"
    check_accuracy(modes)
    # Within 4 standard errors (a single trial; coverage is tested for
    # the step and frequency paths).
    for m, w in zip(modes, WN):
        assert abs(m.wn - w) < 4 * m.wn_std
    assert_allclose([m.residue for m in modes], RESIDUES, rtol=0.01)
    # The model driven by the input reproduces the noise-free record.
    fitted = ct.forced_response(modes.model, t, u).outputs
    clean = ct.forced_response(PLANT, t, u).outputs
    assert np.std(fitted - clean) < 0.005 * np.std(clean)


def test_general_input_hold():
    """A held (DAC) input: exact with input_hold='zoh', biased without."""
    t = np.arange(0.0, 30.0, 0.025)
    u = random_steps(2, t)
    y = ct.forced_response(ct.sample_system(PLANT, 0.025, "zoh"), t,
                           u).outputs
    held = estimate_modes((t, y, u), input_hold="zoh")
    assert_allclose(held.wn, WN, rtol=1e-9)
    assert_allclose(held.zeta, ZETA, rtol=1e-7)
    assert_allclose([m.residue for m in held], RESIDUES, rtol=1e-7)
    linear = estimate_modes((t, y, u), num_modes=2)
    assert np.max(np.abs(linear.wn / WN - 1)) > 1e-6


def test_method_choice_for_time_data():
    t, y = noisy_step(0)
    step = estimate_modes((t, y, np.ones_like(t)), method="arx")
    check_accuracy(step)
    assert step.method == "ARX + NLS"
    with pytest.raises(ValueError, match="method='era' needs a zero input"):
        estimate_modes((t, y, np.sin(t)), method="era")
    with pytest.raises(ValueError, match="method='arx' needs a nonzero"):
        estimate_modes((t, y), method="arx")


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"zeta_max": 1.5}, ValueError, r"zeta_max must be in \(0, 1\)"),
    ({"confidence": 1.0}, ValueError, r"confidence must be in \(0, 1\)"),
    ({"num_modes": 0}, ValueError, "num_modes must be >= 1"),
    ({"num_modes": 1.5}, TypeError, "num_modes must be an integer"),
    ({"max_order": 1}, ValueError, "max_order must be >= 2"),
    ({"kind": "bode"}, ValueError, "kind must be one of"),
    ({"method": "vector_fitting"}, ValueError, "method for time data"),
    ({"weighting": "log"}, ValueError, "weighting must be"),
    ({"frequency_unit": "rpm"}, ValueError, "frequency_unit must be"),
    ({"psd_damping": "peak"}, ValueError, "psd_damping must be"),
    ({"input_hold": "foh"}, ValueError, "input_hold must be"),
    ({"timepts": np.arange(5)}, ct.ControlArgument, "timepts given twice"),
])
def test_bad_arguments(kwargs, exc, match):
    data = ct.step_response(PLANT, np.arange(0.0, 20.0, 0.025))
    data = (data.time, data.outputs)
    with pytest.raises(exc, match=match):
        estimate_modes(data, **kwargs)


def test_bad_data_types():
    with pytest.raises(TypeError, match="data must be"):
        estimate_modes("record.csv")
    with pytest.raises(TypeError, match="frequency data must be"):
        estimate_modes((np.arange(5), np.arange(5)), kind="frequency")
    with pytest.raises(ct.ControlArgument, match="timepts is needed"):
        estimate_modes(np.arange(50.0))
    with pytest.raises(ct.ControlArgument, match="does not match data"):
        estimate_modes(noisy_frd(0), kind="time")
    with pytest.raises(ct.ControlArgument, match="apply to time data"):
        estimate_modes(noisy_frd(0), timepts=np.arange(3))
    with pytest.raises(ValueError, match="at least 20 samples"):
        estimate_modes((np.arange(10.0), np.arange(10.0)))


def test_non_convergence_warns(monkeypatch):
    """A fit stopped by its evaluation budget warns and still returns."""
    solve = fit.solve

    def stopped(model, x0, wn_max, **kwargs):
        res = solve(model, x0, wn_max, **kwargs)
        res.success, res.message = False, "budget exhausted"
        return res

    monkeypatch.setattr(fit, "solve", stopped)
    with pytest.warns(ConvergenceWarning, match="budget exhausted"):
        modes = estimate_modes(noisy_frd(0))
    assert len(modes) == 2
