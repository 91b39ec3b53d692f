"""Specified-insensitivity (SI) and unity-magnitude (negative) shapers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers import _validate
from control_shapers.exceptions import ConvergenceWarning
from control_shapers.families import insensitive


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
    narrow = cs.SI.from_hz((0.97, 1.03), vtol=0.05)
    wide = cs.SI.from_hz((0.85, 1.15), vtol=0.05)
    assert len(narrow) == 2 and len(wide) == 3
    np.testing.assert_allclose(wide.wn_range, (2 * np.pi * 0.85,
                                               2 * np.pi * 1.15))
    assert wide.residual_vibration(2 * np.pi * np.linspace(0.85, 1.15, 2001)
                                   ).max() <= 0.05 * (1 + 1e-6)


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
    (dict(wn_range=(0.5, 1.0), vtol=1e-300),
     r"vtol must be in \[0.001, 1\) for a shortest-filter design"),
    (dict(wn_range=(0.5, 1.0), num_impulses=1), "num_impulses must be"),
])
def test_si_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cs.SI(**kwargs)


def test_shortest_filter_designs_share_the_tolerance_floor():
    # One floor for every shortest-filter design (the EI family's too);
    # the insensitivity band of a given shaper takes any tolerance.
    match = r"vtol must be in \[0.001, 1\)"
    with pytest.raises(ValueError, match=match):
        cs.tolerance_design(cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0),
                            vtol=1e-4)
    with pytest.raises(ValueError, match=match):
        cs.shortest_filter([0.9, 1.0, 1.1], vtol=1e-4)
    with pytest.raises(ValueError, match=match):
        cs.si_from_modes([((0.9, 1.1), 0.01)], vtol=1e-4)
    assert len(cs.ZV(1.0).insensitivity(1.0, vtol=1e-6)) == 2


# -- unity-magnitude shapers ---------------------------------------------------
def test_umzv_undamped_closed_form():
    um = cs.UMZV.from_hz(1.0)
    np.testing.assert_array_equal(um.amplitudes, [1, -1, 1])
    np.testing.assert_allclose(um.times, [0, 1 / 6, 1 / 3], atol=1e-12)
    assert um.residual_vibration(2 * np.pi) < 1e-12
    assert um.duration < cs.ZV.from_hz(1.0).duration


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
    um = cs.UMZVD.from_hz(1.0)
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


# -- the SI search and the interval helper -------------------------------------
def test_si_constructor_is_the_module_search():
    # SI.__init__ validates and calls _shortest_insensitive on the band
    # normalised to its geometric centre.
    si = cs.SI((0.9, 1.1), vtol=0.05)
    center = np.sqrt(0.9 * 1.1)
    violation, amplitudes, times, worst, infeasible = \
        insensitive._shortest_insensitive(
            (0.9 / center, 1.1 / center), np.array([0.0]), np.array([0.0]),
            0.05, list(range(2, 11)))
    assert violation == 0 and worst == si.max_vibration and not infeasible
    # (The Shaper merges impulses that coincide.)
    assert si == cs.Shaper(amplitudes, times / center)


def test_si_dampings():
    assert insensitive._si_dampings(0.1)[0] == 0.1
    # A damping range may be a single value (closed interval).
    value, zetas, fine = insensitive._si_dampings((0.1, 0.1))
    assert value == (0.1, 0.1)
    np.testing.assert_array_equal(zetas, np.full(5, 0.1))
    assert fine.size == 21
    with pytest.raises(ValueError, match=r"zeta\[1\] must be in \[0, 1\)"):
        insensitive._si_dampings((0.1, 1.0))
    with pytest.raises(ValueError, match="zeta range must be a pair"):
        insensitive._si_dampings((0.1, 0.2, 0.3))


@pytest.mark.parametrize("value, kwargs, error, match", [
    ((1.0, 0.5), {}, ValueError, r"x range must satisfy low < high, got "
                                 r"\(1.0, 0.5\)"),
    ((1.0, 1.0), {}, ValueError, "x range must satisfy low < high"),
    ((0.0, 1.0), dict(positive=True), ValueError,
     "x range must satisfy 0 < low < high"),
    ((2.0, 1.0), dict(closed=True), ValueError, "low <= high"),
    (3.0, {}, ValueError, r"x range must be a pair \(low, high\), got 3.0"),
    ((1.0, 2.0, 3.0), {}, ValueError, "x range must be a pair"),
    (("a", 1.0), {}, TypeError, r"x\[0\] must be a real number"),
    ((0.0, np.inf), {}, ValueError, r"x\[1\] must be finite"),
    ((True, 2.0), {}, TypeError, r"x\[0\] must be a real number"),
])
def test_interval_errors(value, kwargs, error, match):
    with pytest.raises(error, match=match):
        _validate.interval(value, "x", **kwargs)


def test_interval_values():
    assert _validate.interval([1, np.float32(2.5)], "x") == (1.0, 2.5)
    assert _validate.interval(np.array([-1.0, -1.0]), "x", closed=True) == \
        (-1.0, -1.0)
    low, high = _validate.interval((0.5, 1.0), "wn_range", positive=True)
    assert type(low) is float and type(high) is float
    with pytest.raises(ValueError, match="wn_range must satisfy"):
        _validate.interval((-1.0, 1.0), "wn_range", positive=True)
