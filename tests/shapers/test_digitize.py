"""Digital implementation: Shaper.digitize and the discrete FIR filter."""

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs


def test_zv_45hz_at_1khz_nearest_vs_split():
    zv = cs.ZV.from_hz(45.0)
    near = zv.digitize(1e-3, method="nearest")
    split = zv.digitize(1e-3)                      # the default
    V_near = near.residual_vibration(2 * np.pi * 45.0)
    assert 0.01 < V_near < 0.03                    # "about 2 %"
    # Undamped ZV: 0.5 + 0.5 exp(-s T) with T rounded to 11 ms leaves
    # |cos(w T / 2)|.
    np.testing.assert_allclose(V_near, abs(np.cos(np.pi * 45.0 * 0.011)),
                               rtol=1e-12)
    assert split.residual_vibration(2 * np.pi * 45.0) < 1e-12
    np.testing.assert_allclose(split.amplitudes.sum(), 1.0, rtol=1e-14)
    np.testing.assert_allclose(split.times, [0, 0.011, 0.012], atol=1e-15)
    report = cs.digitize_residuals(zv, 1e-3)
    np.testing.assert_allclose(report["nearest"], V_near)
    assert report["split"] < 1e-12 and report["continuous"] < 1e-12
    assert report["split"] < report["linear"] < report["nearest"]


def test_linear_split_keeps_sum_and_first_moment():
    shaper = cs.Shaper([0.3, 0.7], [0.0, 0.01234])
    lin = shaper.digitize(1e-3)     # no design mode: falls back to linear
    assert lin == shaper.digitize(1e-3, "linear")
    np.testing.assert_allclose(lin.amplitudes.sum(), 1.0)
    np.testing.assert_allclose(lin.amplitudes @ lin.times,
                               shaper.amplitudes @ shaper.times, rtol=1e-12)


def test_on_grid_impulses_unchanged():
    zv = cs.ZV.from_hz(1.0)             # impulses at 0 and 0.5 s
    for method in ("split", "nearest", "linear"):
        out = zv.digitize(0.01, method)
        assert len(out) == 2 and np.all(np.isfinite(out.amplitudes))
        np.testing.assert_allclose(out.amplitudes, zv.amplitudes)
        np.testing.assert_allclose(out.times, zv.times)


@settings(max_examples=60)
@given(wn=st.floats(1.0, 300.0), zeta=st.floats(0.0, 0.3),
       dt=st.floats(1e-4, 5e-3))
def test_split_keeps_zero_vibration(wn, zeta, dt):
    # Away from the Nyquist frequency (wn dt < 2).
    if wn * dt > 2:
        dt = 2 / wn
    shaper = cs.ZVD(wn, zeta)
    digital = shaper.digitize(dt)
    assert digital.residual_vibration(wn, zeta) < 1e-9
    steps = digital.times / dt
    np.testing.assert_allclose(steps, np.rint(steps), atol=1e-9)
    np.testing.assert_allclose(digital.amplitudes.sum(), 1.0, rtol=1e-12)
    assert len(set(np.rint(steps).astype(int))) == len(digital)


def test_split_multimode_keeps_all_zeros():
    poles = [-0.05 + 1j, 2.5 * (-0.02 + 1j * np.sqrt(1 - 0.02 ** 2))]
    tdf = cs.from_poles(poles)
    digital = tdf.digitize(0.07)
    assert np.abs(digital(np.array(poles))).max() < 1e-12
    assert np.abs(tdf.digitize(0.07, "nearest")(np.array(poles))).max() > 1e-3


def test_explicit_mode_in_rad_per_s():
    shaper = cs.Shaper([0.5, 0.5], [0.0, 1 / 90])   # ZV at 45 Hz, no .wn
    out = shaper.digitize(1e-3, wn=2 * np.pi * 45.0)
    assert out.residual_vibration(2 * np.pi * 45.0) < 1e-12


def test_digital_fir_in_series_matches_continuous_prediction():
    dt = 1e-3
    wn, zeta = 2 * np.pi * 45.0, 0.02
    zv = cs.ZV(wn, zeta)
    plant = ct.tf([wn ** 2], [1, 2 * zeta * wn, wn ** 2])
    plant_d = ct.sample_system(plant, dt, "zoh")
    timepts = np.arange(0, 0.2, dt)
    for method in ("nearest", "split"):
        digital = zv.digitize(dt, method)
        fir = digital.to_tf(dt)               # no rounding needed
        assert fir.isdtime() and fir.dt == dt
        series = ct.series(fir, plant_d)
        resp = ct.forced_response(series, timepts, np.ones_like(timepts))
        # The recorded input is the unit step (constant from t = 0), so
        # the measurement is relative to the unshaped step at t = 0: it
        # exceeds the classic ratio by exp(sigma T_n).
        measured = cs.measured_residual_vibration(
            resp, wn, zeta, after=digital.duration) * np.exp(
                -zeta * wn * digital.duration)
        predicted = digital.residual_vibration(wn, zeta)
        np.testing.assert_allclose(measured, predicted, rtol=1e-6,
                                   atol=1e-9)
    assert predicted < 1e-9


def test_digitize_errors():
    zv = cs.ZV(1.0)
    with pytest.raises(ValueError, match="method must be"):
        zv.digitize(0.1, "round")
    with pytest.raises(ValueError, match="dt must be > 0"):
        zv.digitize(-1.0)
    with pytest.raises(TypeError, match="dt must be a real number"):
        zv.digitize("0.1")
    with pytest.raises(ValueError, match="dt=4.94066e-324 s is too small"):
        zv.digitize(5e-324)
    with pytest.raises(ValueError, match="Nyquist"):
        cs.ZV(1.0).digitize(np.pi * 0.3, wn=1 / 0.3)
    # Frequencies are rad/s: there is no hertz flag to misread.
    with pytest.raises(TypeError, match="Hz"):
        zv.digitize(0.1, wn=1.0, Hz=True)
    with pytest.raises(ValueError, match="wn is required"):
        cs.digitize_residuals(cs.Shaper([1.0], [0.0]), 0.1)


def test_derived_shapers_keep_their_design_modes():
    # Renaming, powers and cascades keep the modes, so digitize() still
    # keeps the zeros instead of falling back to the linear split.
    zv = cs.ZV.from_hz(45.0, 0.05)
    zvd = cs.ZVD.from_hz(45.0, 0.05)
    for shaper in (zv.with_name("mine"), zv ** 2, 2.0 * zv, zv * zvd):
        np.testing.assert_allclose(shaper.design_poles, zv.design_poles)
        digital = shaper.digitize(1e-3)
        assert digital.residual_vibration(2 * np.pi * 45.0, 0.05) < 1e-12
    two = cs.ZV(1.0) * cs.ZV(3.0)
    assert two.design_poles.size == 2
    assert cs.Shaper([0.5, 0.5], [0.0, 1.0]).design_poles.size == 0


def test_digitize_honours_a_given_zeta():
    zv = cs.ZV.from_hz(45.0)
    wn = 2 * np.pi * 45.0
    split = zv.digitize(1e-3, zeta=0.2)
    np.testing.assert_allclose(
        split.amplitudes, zv.digitize(1e-3, wn=wn, zeta=0.2).amplitudes)
    damped = cs.ZV.from_hz(45.0, 0.2)
    assert damped.digitize(1e-3, zeta=0.2) == damped.digitize(1e-3)
    assert damped.digitize(1e-3, zeta=0.2).residual_vibration(wn, 0.2) \
        < 1e-12
    with pytest.raises(ct.ControlArgument, match="zeta needs wn"):
        cs.Shaper([0.5, 0.5], [0.0, 0.0111]).digitize(1e-3, zeta=0.1)
