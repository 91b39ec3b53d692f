"""estimate_modes against known truth: no mode from noise, copies and
pickles, bounded inputs, and the damping intervals carried into design.

Seeded records of one- and two-mode plants; the truth is the simulated
plant's modes.
"""

import copy
import io
import pickle

import control as ct
import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.identify import ModeEstimates, _data, _estimators, estimate_modes
from control_shapers.identify import _fit as fit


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


# -- the measured quantity ---------------------------------------------------
AXIS_WN, AXIS_ZETA = 2 * np.pi * 41.3, 0.071


def _axis(output):
    s = ct.tf("s")
    g = ct.tf([AXIS_WN ** 2], [1.0, 2 * AXIS_ZETA * AXIS_WN, AXIS_WN ** 2])
    return {"displacement": g, "velocity": s * g, "acceleration": s * s * g}[
        output]


def _spectrum(output, seed, n=64000, fs=3200.0):
    rng = np.random.default_rng(seed)
    disc = ct.c2d(ct.ss(_axis(output)), 1 / fs, "tustin")
    y = ct.forced_response(disc, np.arange(n) / fs,
                           rng.standard_normal(n)).outputs
    y = y + 0.05 * np.std(y) * rng.standard_normal(n)
    f, p = scipy.signal.welch(y, fs=fs, nperseg=4096)
    keep = f < 0.4 * fs
    return f[keep], p[keep]


@pytest.mark.parametrize("output", ["displacement", "velocity",
                                    "acceleration"])
def test_spectrum_of_each_quantity_covers_the_truth(output):
    hits = 0
    for seed in range(4):
        modes = estimate_modes(_spectrum(output, seed), kind="psd",
                               frequency_unit="Hz", output=output)
        assert len(modes) == 1
        lo, hi = modes[0].wn_interval
        hits += lo < AXIS_WN < hi
        assert abs(modes[0].wn / AXIS_WN - 1) < 0.02
    assert hits >= 3


@pytest.mark.slow
@pytest.mark.parametrize("output", ["displacement", "velocity",
                                    "acceleration"])
def test_spectrum_coverage_85_to_100_percent(output):
    seeds = range(40)
    hits = 0
    for seed in seeds:
        modes = estimate_modes(_spectrum(output, 1000 + seed), kind="psd",
                               frequency_unit="Hz", output=output)
        lo, hi = modes[0].wn_interval if len(modes) == 1 else (0, 0)
        hits += lo < AXIS_WN < hi
    assert 0.85 * len(seeds) <= hits <= len(seeds)


def test_acceleration_spectrum_model_is_the_acceleration():
    f, p = _spectrum("acceleration", 0)
    modes = estimate_modes((f, p), kind="psd", frequency_unit="Hz",
                           output="acceleration")
    w = 2 * np.pi * f
    fitted = np.abs(cplx(ct.frequency_response(modes.model, w))) ** 2
    # Near the peak the model (less the background) follows the data.
    near = np.abs(w / modes[0].wn - 1) < modes[0].zeta
    ratio = fitted[near] / (p[near] - modes.offset)
    assert np.all((ratio > 0.5) & (ratio < 2.0))


def cplx(resp):
    return np.squeeze(resp.magnitude * np.exp(1j * resp.phase))


@pytest.mark.parametrize("output,power", [("velocity", 1),
                                          ("acceleration", 2)])
def test_frequency_response_of_velocity_and_acceleration(output, power):
    omega = np.linspace(100.0, 500.0, 400)
    h = cplx(ct.frequency_response(_axis(output), omega))
    rng = np.random.default_rng(5)
    e = (rng.standard_normal(omega.size)
         + 1j * rng.standard_normal(omega.size)) / np.sqrt(2)
    frd = ct.frd(h * (1 + 0.01 * e), omega)
    modes = estimate_modes(frd, output=output)
    assert len(modes) == 1
    lo, hi = modes[0].wn_interval
    assert lo < AXIS_WN < hi
    # The residue is the displacement's: wn**2 / (2j wd) for g above.
    wd = AXIS_WN * np.sqrt(1 - AXIS_ZETA ** 2)
    assert modes[0].residue == pytest.approx(AXIS_WN ** 2 / (2j * wd),
                                             rel=0.02)


def test_bad_output():
    t, y, u = _one_mode_step(0)
    with pytest.raises(ValueError, match="output must be one of"):
        estimate_modes((t, y, u), output="jerk")


# -- data checks relative to the data ------------------------------------------
def test_metres_and_nanometres_give_the_same_modes():
    t, y, u = _one_mode_step(4)
    ref = estimate_modes((t, y, u))
    for scale in (1e-9, 1e6):
        other = estimate_modes((t, scale * y, scale * u))
        np.testing.assert_allclose(other.wn, ref.wn, rtol=1e-9)
        np.testing.assert_allclose(other.zeta, ref.zeta, rtol=1e-8)
        assert other[0].wn_std == pytest.approx(ref[0].wn_std, rel=1e-6)


def test_a_one_nanometre_step_is_a_step():
    t, y, u = _one_mode_step(4)
    u = 1e-9 * u
    u[:50] = 0.0                         # at rest, then a 1 nm step
    y = 1e-9 * np.concatenate([np.zeros(50), y[:-50]])
    modes = estimate_modes((t, y, u))
    assert modes.method == "ERA + NLS" and len(modes) == 1
    assert abs(modes[0].wn - 2.0) < 0.01


def test_epoch_float32_and_rounded_time_stamps():
    t, y, u = _one_mode_step(5)
    ref = estimate_modes((t, y, u))
    for stamps in (1.7e9 + t, (100.0 + t).astype(np.float32),
                   np.round(8000.0 + t, 3)):
        modes = estimate_modes((stamps, y, u))
        np.testing.assert_allclose(modes.wn, ref.wn, rtol=1e-6)


def test_jittered_unsorted_and_swapped_records_are_named():
    t, y, u = _one_mode_step(6)
    jitter = t + 0.05 * (t[1] - t[0]) * np.random.default_rng(0).random(t.size)
    with pytest.raises(ValueError, match="uniform grid"):
        estimate_modes((jitter, y, u))
    shuffled = t.copy()
    shuffled[[10, 11]] = shuffled[[11, 10]]
    with pytest.raises(ValueError, match="strictly increasing.*sort"):
        estimate_modes((shuffled, y, u))
    with pytest.raises(ValueError, match="swapped"):
        estimate_modes((t, u, y))
    with pytest.raises(ct.ControlDimension, match="inputs has"):
        estimate_modes((t, y, u[:-3]))


def test_clipped_noisy_record_is_refused():
    t, y, u = _one_mode_step(7)
    with pytest.raises(ValueError, match="clipped"):
        estimate_modes((t, np.minimum(y, 1.5), u))


def test_short_record_warns():
    t, y, u = _one_mode_step(8, n=60, dt=0.2)
    with pytest.warns(cs.exceptions.ConvergenceWarning, match="few"):
        try:
            estimate_modes((t, y, u))
        except ValueError:
            pass


def test_record_longer_than_the_limit_is_refused(monkeypatch):
    monkeypatch.setattr(_data, "MAX_SAMPLES", 1000)
    t, y, u = _one_mode_step(0)
    with pytest.raises(ValueError, match="decimate"):
        estimate_modes((t, y, u))


# -- long records: block means -------------------------------------------------
def test_long_step_record_in_block_means_keeps_the_modes_and_residues():
    wn, zeta, n, dt = 2.0, 0.02, 200_000, 5e-4
    t = np.arange(n) * dt
    plant = ct.tf([wn ** 2], [1.0, 2 * zeta * wn, wn ** 2])
    y = ct.step_response(plant, t).outputs
    y = y + 0.01 * np.std(y) * np.random.default_rng(9).standard_normal(n)
    modes = estimate_modes((t, y, np.ones(n)))
    assert len(modes) == 1
    lo, hi = modes[0].wn_interval
    assert lo < wn < hi
    wd = wn * np.sqrt(1 - zeta ** 2)
    assert modes[0].residue == pytest.approx(wn ** 2 / (2j * wd), rel=1e-3)
    # Its step response fits the record (offset: the final value).
    model = ct.step_response(modes.model, t[::1000]).outputs
    np.testing.assert_allclose(model, ct.step_response(plant, t[::1000])
                               .outputs, atol=5e-3)


def test_input_model_jacobian_matches_finite_differences():
    rng = np.random.default_rng(0)
    u = rng.standard_normal(400)
    for hold, q in (("linear", 1), ("zoh", 1), ("linear", 4)):
        model = fit.InputModel(u, rng.standard_normal(400), 0.01, 2, hold, q)
        x = model.pack(np.array([3.0, 7.0]), np.array([0.05, 0.1]),
                       np.array([1 + 2j, -0.5 + 1j]), 0.3, 0.1)
        jac = model.jacobian(x)
        num = np.empty_like(jac)
        for k in range(x.size):
            h = 1e-6 * max(abs(x[k]), 1.0)
            up, down = x.copy(), x.copy()
            up[k] += h
            down[k] -= h
            num[:, k] = (model.residuals(up) - model.residuals(down)) / (2 * h)
        np.testing.assert_allclose(jac, num, atol=1e-7 * np.abs(num).max())


# -- the CSV reader --------------------------------------------------------------
def test_read_measurement_csv_round_trip(tmp_path):
    path = tmp_path / "resonances_x.csv"
    t = 8000.0 + np.arange(50) / 3200.0
    data = np.column_stack([t, np.sin(t), np.cos(t), np.full(50, 9.81)])
    with open(path, "w") as f:
        f.write("#time,accel_x,accel_y,accel_z\n# a comment\n")
        np.savetxt(f, data, delimiter=",", fmt="%.6f")
    record = cs.read_measurement_csv(path)
    assert list(record) == ["time", "accel_x", "accel_y", "accel_z"]
    np.testing.assert_allclose(record["time"], t, atol=5e-7)
    np.testing.assert_allclose(record["accel_x"], np.sin(t), atol=5e-7)
    assert cs.read_measurement_csv(str(path)).keys() == record.keys()


@pytest.mark.parametrize("text,match", [
    ("", "first line must name"),
    ("#time,a,a\n1,2,3\n", "repeats"),
    ("#time,a\n1,2,3\n", "line 2 has 3 values"),
    ("#time,a\n1,x\n", "not a number"),
    ("#time,,a\n1,2,3\n", "first line must name"),
])
def test_read_measurement_csv_names_the_problem(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        cs.read_measurement_csv(path)


def test_read_measurement_csv_bad_type():
    with pytest.raises(TypeError, match="fname"):
        cs.read_measurement_csv(12)


@settings(max_examples=40, deadline=None)
@given(st.text(max_size=200))
def test_read_measurement_csv_hostile_text(text):
    try:
        out = cs.read_measurement_csv(io.StringIO(text))
    except ValueError:
        return
    assert all(v.ndim == 1 for v in out.values())


# -- weighting chosen from the data ----------------------------------------------
TWO_WN = np.array([2.0, 7.0])


def _two_mode_frd(seed, noise, additive, omega=None):
    omega = np.linspace(0.5, 12.0, 300) if omega is None else omega
    plant = (ct.tf([4.0], [1.0, 0.08, 4.0])
             + ct.tf([24.5], [1.0, 0.7, 49.0]))
    h = cplx(ct.frequency_response(plant, omega))
    rng = np.random.default_rng(seed)
    e = (rng.standard_normal(omega.size)
         + 1j * rng.standard_normal(omega.size)) / np.sqrt(2)
    scale = np.sqrt(np.mean(np.abs(h) ** 2)) if additive else np.abs(h)
    return ct.frd(h + noise * scale * e, omega)


@pytest.mark.parametrize("additive,noise", [
    (True, 0.3), (False, 0.01), (False, 0.05), (False, 0.3), (True, 0.01),
    (True, 0.03), (True, 0.05)])
def test_frf_noise_of_either_kind_gives_the_true_number_of_modes(
        additive, noise):
    """The default weighting ('auto') on a 300-point grid that barely
    resolves the 2 rad/s mode."""
    for seed in range(3):
        modes = estimate_modes(_two_mode_frd(seed, noise, additive))
        assert len(modes) == 2, (seed, modes)
        np.testing.assert_allclose(modes.wn, TWO_WN, rtol=0.02)


@pytest.mark.parametrize("weighting", ["uniform", "auto"])
def test_frf_additive_noise_explicit_weighting(weighting):
    for seed in range(3):
        modes = estimate_modes(_two_mode_frd(seed, 0.01, True),
                               weighting=weighting)
        assert len(modes) == 2, (seed, modes)
        np.testing.assert_allclose(modes.wn, TWO_WN, rtol=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("additive", [True, False])
def test_frf_noise_true_number_of_modes_95_percent(additive):
    """Additive or multiplicative noise of 1-30 %, 30 seeds each: the true
    number of modes in at least 95 % of the records; up to 10 % noise
    each true frequency inside its interval in at least 85 % (at 30 %
    the linearised intervals are too narrow)."""
    right = covered = total = small = 0
    for noise in (0.01, 0.03, 0.1, 0.3):
        for seed in range(30):
            modes = estimate_modes(_two_mode_frd(1000 + seed, noise,
                                                 additive))
            total += 1
            right += len(modes) == 2
            if len(modes) == 2 and noise <= 0.1:
                small += 1
                covered += all(m.wn_interval[0] < w < m.wn_interval[1]
                               for m, w in zip(modes, TWO_WN))
    assert right >= 0.95 * total
    assert covered >= 0.85 * small


@pytest.mark.slow
def test_end_to_end_si_holds_on_the_true_plant_95_percent():
    """Step records -> modes -> SI over the intervals (damping included,
    the default) -> V <= 5 % on the true mode in >= 95 % of the seeds."""
    wn, zeta = 2.0, 0.02
    seeds = range(20)
    passed = 0
    for seed in seeds:
        t, y, u = _one_mode_step(200 + seed)
        result = cs.si_from_modes(estimate_modes((t, y, u)), vtol=0.05)
        passed += result.shaper.residual_vibration(wn, zeta) <= 0.05
    assert passed >= 0.95 * len(seeds)


def test_frf_of_a_step_record():
    """The FFT of a step's increments over the FFT of the input's."""
    dt, n = 0.01, 6000
    plant = (ct.tf([4.0], [1.0, 0.08, 4.0])
             + ct.tf([24.5], [1.0, 0.7, 49.0]))
    t = np.arange(n) * dt
    y = ct.step_response(plant, t).outputs
    y = y + 0.01 * np.random.default_rng(2).standard_normal(n)
    du = np.zeros(n)
    du[0] = 1.0
    h = np.fft.rfft(np.diff(np.concatenate([[0.0], y]))) / np.fft.rfft(du)
    w = 2 * np.pi * np.fft.rfftfreq(n, dt)
    keep = (w > 0.5) & (w < 15.0)
    modes = estimate_modes(ct.frd(h[keep], w[keep]))
    assert len(modes) == 2
    for m, wn in zip(modes, TWO_WN):
        assert m.wn_interval[0] < wn < m.wn_interval[1]


def test_noise_level_reads_additive_and_relative_parts():
    omega = np.linspace(0.5, 12.0, 2000)
    h = 1.0 / (1.0 + 1j * omega)
    rng = np.random.default_rng(0)
    e = rng.standard_normal(omega.size) + 1j * rng.standard_normal(omega.size)
    additive = _estimators._noise_level(h + 0.01 * e, np.abs(h))
    relative = _estimators._noise_level(h * (1 + 0.01 * e), np.abs(h))
    assert np.ptp(additive) / additive.mean() < 0.3      # flat
    ratio = relative / np.abs(h)
    assert np.ptp(ratio) / ratio.mean() < 0.3            # proportional


def test_more_modes_than_the_data_support_is_refused():
    t, y, u = _one_mode_step(0, n=19200, dt=0.005)
    with pytest.raises(ValueError, match="num_modes=8 .*more modes than the "
                                         "data support|num_modes=8 but only"):
        estimate_modes((t, y, u), num_modes=8)
