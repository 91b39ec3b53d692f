"""Specified-insensitivity (SI) and unity-magnitude (negative) shapers."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import control_shapers as cs
from control_shapers.exceptions import ConvergenceWarning


def fine_max(shaper, band, zetas=(0.0,)):
    w = np.linspace(band[0], band[1], 20001)
    return max(float(shaper.residual_vibration(w, z).max()) for z in zetas)


# -- SI ------------------------------------------------------------------------
@pytest.mark.parametrize("band, zeta", [((0.9, 1.1), 0.0),
                                        ((0.8, 1.25), 0.1)])
def test_si_meets_tolerance_on_fine_grid(band, zeta):
    si = cs.SI(band, zeta, vtol=0.05)
    assert si.success
    assert fine_max(si, band, [zeta]) <= 0.05 * (1 + 1e-6)
    assert si.max_vibration <= 0.05 * (1 + 1e-6)
    assert np.all(si.amplitudes >= 0)
    np.testing.assert_allclose(si.amplitudes.sum(), 1.0, rtol=1e-12)
    assert si.times[0] == 0
    # The tolerance is active: a shorter shaper would break it.
    assert si.max_vibration > 0.05 * (1 - 1e-4)


def test_si_damping_range():
    si = cs.SI((0.85, 1.15), (0.0, 0.05), vtol=0.05)
    assert si.success and si.zeta == (0.0, 0.05)
    assert fine_max(si, (0.85, 1.15), np.linspace(0, 0.05, 41)) <= \
        0.05 * (1 + 1e-5)
    # Designing for zeta = 0 alone does not cover the damping range.
    single = cs.SI((0.85, 1.15), 0.0, vtol=0.05)
    assert fine_max(single, (0.85, 1.15), [0.05]) > 0.05


@pytest.mark.parametrize("family", [cs.EI, cs.TwoHumpEI, cs.ThreeHumpEI])
def test_si_no_longer_than_ei_family_for_same_band(family):
    shaper = family(1.0, vtol=0.05)
    band = shaper.insensitivity(1.0, vtol=0.05)
    si = cs.SI(band, vtol=0.05)
    assert si.success
    assert si.duration <= shaper.duration * (1 + 1e-6)
    assert len(si) == len(shaper)


def test_si_chooses_number_of_impulses_and_hz():
    narrow = cs.SI((0.97, 1.03), vtol=0.05, Hz=True)
    wide = cs.SI((0.85, 1.15), vtol=0.05, Hz=True)
    assert len(narrow) == 2 and len(wide) == 3
    np.testing.assert_allclose(wide.wn_range, (2 * np.pi * 0.85,
                                               2 * np.pi * 1.15))
    assert wide.residual_vibration(np.linspace(0.85, 1.15, 2001),
                                   Hz=True).max() <= 0.05 * (1 + 1e-6)


def test_si_scales_with_frequency():
    a = cs.SI((0.9, 1.1))
    b = cs.SI((9.0, 11.0))
    np.testing.assert_allclose(a.times, 10 * b.times, rtol=1e-6, atol=1e-9)


def test_si_infeasible_warns():
    with pytest.warns(ConvergenceWarning, match="no shaper with at most 2"):
        si = cs.SI((0.5, 1.5), num_impulses=2)
    assert not si.success


@pytest.mark.parametrize("kwargs, match", [
    (dict(wn_range=(1.0, 0.5)), "wn_range must satisfy"),
    (dict(wn_range=3.0), "wn_range must be a pair"),
    (dict(wn_range=(0.5, 1.0), zeta=1.2), "zeta must be in"),
    (dict(wn_range=(0.5, 1.0), zeta=(0.2, 0.1)), "zeta range"),
    (dict(wn_range=(0.5, 1.0), vtol=1.5), "vtol must be in"),
    (dict(wn_range=(0.5, 1.0), num_impulses=1), "num_impulses must be"),
])
def test_si_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cs.SI(**kwargs)


# -- unity-magnitude shapers ---------------------------------------------------
def test_umzv_undamped_closed_form():
    um = cs.UMZV(1.0, Hz=True)
    np.testing.assert_array_equal(um.amplitudes, [1, -1, 1])
    np.testing.assert_allclose(um.times, [0, 1 / 6, 1 / 3], atol=1e-12)
    assert um.residual_vibration(1.0, Hz=True) < 1e-12
    assert um.duration < cs.ZV(1.0, Hz=True).duration


@settings(max_examples=25)
@given(wn=st.floats(0.1, 100.0), zeta=st.floats(0.0, 0.7))
def test_umzv_exact_at_any_supported_damping(wn, zeta):
    um = cs.UMZV(wn, zeta)
    assert um.residual_vibration(wn, zeta) < 1e-10
    np.testing.assert_array_equal(um.amplitudes, [1, -1, 1])
    assert np.all(np.diff(um.times) > 0)
    assert um.duration < cs.ZV(wn, zeta).duration


@settings(max_examples=25)
@given(zeta=st.floats(0.0, 0.5))
def test_umzvd_zero_vibration_and_slope(zeta):
    um = cs.UMZVD(2.0, zeta)
    np.testing.assert_array_equal(um.amplitudes, [1, -1, 1, -1, 1])
    assert um.residual_vibration(2.0, zeta) < 1e-10
    # Zero slope: V grows quadratically away from wn.
    h = 1e-3
    V = um.residual_vibration(2.0 * np.array([1 - h, 1 + h]), zeta)
    assert V.max() < 50 * h ** 2
    assert um.duration < cs.ZVD(2.0, zeta).duration


def test_umzvd_undamped_times():
    um = cs.UMZVD(1.0, Hz=True)
    np.testing.assert_allclose(
        um.times, [0, 0.089513, 0.366234, 0.642955, 0.732468], atol=2e-6)
    # Symmetric undamped solution.
    np.testing.assert_allclose(um.times[::-1][0] - um.times[::-1],
                               um.times, atol=1e-12)


def test_unity_magnitude_is_on_off_command():
    um = cs.UMZVD(1.0, 0.1)
    levels = np.cumsum(um.amplitudes)
    np.testing.assert_array_equal(levels, [1, 0, 1, 0, 1])


@pytest.mark.parametrize("cls, limit", [(cs.UMZV, 0.7), (cs.UMZVD, 0.5)])
def test_unity_magnitude_damping_limit(cls, limit):
    cls(1.0, limit)
    with pytest.raises(ValueError, match=rf"zeta must be in \[0, {limit}\]"):
        cls(1.0, limit + 0.01)
    with pytest.raises(ValueError, match="zeta must be in"):
        cls(1.0, -0.1)
    with pytest.raises(ValueError, match="wn must be > 0"):
        cls(-1.0)
