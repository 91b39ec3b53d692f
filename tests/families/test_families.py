"""Tests of the shaper families against closed forms and their definitions."""

import ast
import pathlib
import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal
from scipy.optimize import minimize_scalar

import control_shapers as cs
from control_shapers import families
from control_shapers.families import ei as ei_module
from control_shapers.families import insensitive as insensitive_module
from control_shapers.families import multimode as multimode_module
from control_shapers.families import plant_modes as plant_modes_module
from control_shapers.families import unity as unity_module
from control_shapers.families import zv as zv_module
from control_shapers.plants import _poles as _modes
from control_shapers.shapers._vibration import _vibration_phasor

SQRT2 = np.sqrt(2)
wns = st.floats(0.05, 200.0)
zetas = st.floats(0.0, 0.95)


def damped_half_period_and_ratio(wn, zeta):
    return (np.pi / (wn * np.sqrt(1 - zeta ** 2)),
            np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2)))


# -- pole-cancellation shapers ----------------------------------------------

@pytest.mark.parametrize("zeta", [0.0, 0.1])
def test_zv_closed_form(zeta):
    half, K = damped_half_period_and_ratio(2.0, zeta)
    zv = cs.ZV(2.0, zeta)
    assert_allclose(zv.amplitudes, [1 / (1 + K), K / (1 + K)], rtol=1e-14)
    assert_allclose(zv.times, [0, half], rtol=1e-14)
    assert zv.wn == 2.0 and zv.zeta == zeta and zv.name == "ZV"
    assert zv.num_derivatives == 0
    assert zv.residual_vibration(2.0, zeta) < 1e-14


def test_zv_paper_eq39():
    zv = cs.ZV(1.0, 0.1)
    assert_allclose(zv.amplitudes, [0.5783, 0.4217], atol=5e-5)
    assert_allclose(zv.times, [0, 3.1574], atol=5e-5)


def test_hz_and_read_only():
    assert cs.ZV.from_hz(1.0) == cs.ZV(2 * np.pi)
    assert cs.ZV.from_hz(1.0).wn == 2 * np.pi
    with pytest.raises(AttributeError):
        cs.ZV(1.0).wn = 2.0
    with pytest.raises(AttributeError):
        cs.EI(1.0).vtol = 0.1


@pytest.mark.parametrize("zeta", [0.0, 0.1])
@pytest.mark.parametrize("cls, n", [(cs.ZVD, 1), (cs.ZVDD, 2), (cs.ZVDDD, 3)])
def test_zvd_closed_forms(cls, n, zeta):
    half, K = damped_half_period_and_ratio(1.5, zeta)
    binomial = {1: [1, 2, 1], 2: [1, 3, 3, 1], 3: [1, 4, 6, 4, 1]}[n]
    weights = np.array(binomial) * K ** np.arange(n + 2)
    shaper = cls(1.5, zeta)
    assert_allclose(shaper.amplitudes, weights / weights.sum(), rtol=1e-13)
    assert_allclose(shaper.times, np.arange(n + 2) * half, rtol=1e-13)
    assert shaper.allclose(cs.ZV(1.5, zeta) ** (n + 1), rtol=1e-12,
                           atol=1e-12)
    assert shaper == cs.ZVDn(1.5, zeta, num_derivatives=n)
    assert shaper.residual_vibration(1.5, zeta) < 1e-13


@given(wns, zetas, st.integers(0, 6))
def test_zvdn_is_zv_cascade(wn, zeta, n):
    shaper = cs.ZVDn(wn, zeta, num_derivatives=n)
    assert len(shaper) == n + 2
    assert shaper.allclose(cs.ZV(wn, zeta) ** (n + 1), rtol=1e-12,
                           atol=1e-12)
    assert_allclose(shaper.amplitudes.sum(), 1, rtol=1e-14)
    assert shaper.times[0] == 0


@given(wns, zetas)
def test_zero_vibration_laws(wn, zeta):
    for shaper in (cs.ZV(wn, zeta), cs.MZV(wn, zeta), cs.ZVD(wn, zeta)):
        assert shaper.residual_vibration(wn, zeta) < 1e-12
        assert_allclose(shaper.amplitudes.sum(), 1, rtol=1e-14)


def test_zvd_slope_zero_and_bands():
    # ZVD's residual vibration is flat at wn: a central difference vanishes.
    h = 1e-4
    zvd = cs.ZVD(1.0, 0.1)
    slope = (zvd.residual_vibration(1 + h, 0.1)
             - zvd.residual_vibration(1 - h, 0.1)) / (2 * h)
    assert abs(slope) < 1e-6
    for zeta in (0.0, 0.1):
        widths = [np.diff(cls(1.0, zeta).insensitivity(1.0, zeta, vtol=0.05))[0]
                  for cls in (cs.ZV, cs.ZVD, cs.EI, cs.TwoHumpEI,
                              cs.ThreeHumpEI)]
        assert np.all(np.diff(widths) > 0), widths


@pytest.mark.parametrize("zeta", [0.0, 0.1, 0.3, 0.6])
def test_mzv(zeta):
    half, _ = damped_half_period_and_ratio(3.0, zeta)
    K = np.exp(-0.75 * zeta * np.pi / np.sqrt(1 - zeta ** 2))
    weights = np.array([1 - 1 / SQRT2, SQRT2 - 1, 1 - 1 / SQRT2]) \
        * K ** np.arange(3)
    mzv = cs.MZV(3.0, zeta)
    assert_allclose(mzv.amplitudes, weights / weights.sum(), rtol=1e-14)
    assert_allclose(mzv.times, [0, 0.75 * half, 1.5 * half], rtol=1e-14)
    assert mzv.residual_vibration(3.0, zeta) < 1e-14
    assert mzv.duration < cs.ZVD(3.0, zeta).duration


def test_mzv_undamped_values():
    assert_allclose(cs.MZV(1.0).amplitudes,
                    [1 - 1 / SQRT2, SQRT2 - 1, 1 - 1 / SQRT2], rtol=1e-14)


@pytest.mark.parametrize("zeta", [0.0, 0.1])
def test_time_delay_filter_eqs_1_to_5(zeta):
    A0 = np.exp(zeta * np.pi / np.sqrt(1 - zeta ** 2))
    T = np.pi / np.sqrt(1 - zeta ** 2)
    tdf = cs.TimeDelayFilter(1.0, zeta)
    assert_allclose(tdf.amplitudes, [A0 / (A0 + 1), 1 / (A0 + 1)],
                    rtol=1e-14)
    assert_allclose(tdf.times, [0, T], rtol=1e-14)
    assert tdf.delay == pytest.approx(T, rel=1e-14)
    assert tdf.order == 1 and tdf == cs.ZV(1.0, zeta)
    # Eqs. (3)-(4): the filter zero cancels the pole -zeta wn + j wd.
    pole = complex(-zeta, np.sqrt(1 - zeta ** 2))
    assert abs(tdf(pole)) < 1e-14


def test_time_delay_filter_paper_eq40():
    robust = cs.TimeDelayFilter(1.0, 0.1, order=2)
    # Exact cascade; the paper prints 0.1788, its amplitudes sum to 1.0009.
    assert_allclose(robust.amplitudes, [0.3344, 0.4877, 0.1778], atol=5e-5)
    assert_allclose(robust.amplitudes[-1], 0.4217 ** 2, atol=1e-4)
    assert_allclose(robust.times, [0, 3.1574, 6.3148], atol=5e-5)
    assert robust == cs.ZVD(1.0, 0.1)
    cascade = cs.TimeDelayFilter(1.0, 0.1).cascade(3)
    assert isinstance(cascade, cs.TimeDelayFilter) and cascade.order == 3
    assert cascade == cs.TimeDelayFilter(1.0, 0.1) ** 3
    assert robust.cascade(2).order == 4
    assert robust.delay == pytest.approx(np.pi / np.sqrt(0.99))


# -- extra-insensitive family -----------------------------------------------

def ei_undamped(V):
    return [(1 + V) / 4, (1 - V) / 2, (1 + V) / 4], [0, 0.5, 1]


def two_hump_undamped(V):
    X = (V ** 2 * (np.sqrt(1 - V ** 2) + 1)) ** (1 / 3)
    A1 = (3 * X ** 2 + 2 * X + 3 * V ** 2) / (16 * X)
    return [A1, 0.5 - A1, 0.5 - A1, A1], [0, 0.5, 1, 1.5]


def three_hump_undamped(V):
    A1 = (1 + 3 * V + 2 * np.sqrt(2 * V * (V + 1))) / 16
    A2 = (1 - V) / 4
    return [A1, A2, 1 - 2 * (A1 + A2), A2, A1], [0, 0.5, 1, 1.5, 2]


EI_FAMILY = [(cs.EI, ei_undamped, 1), (cs.TwoHumpEI, two_hump_undamped, 2),
             (cs.ThreeHumpEI, three_hump_undamped, 3)]
DAMPINGS = [0.0, 0.05, 0.1, 0.2, 0.25, 0.3]


def max_zeta(cls):
    return {cs.EI: 0.5, cs.TwoHumpEI: 0.4, cs.ThreeHumpEI: 0.3}[cls]


@pytest.mark.parametrize("vtol", [0.01, 0.05, 0.1])
@pytest.mark.parametrize("cls, closed_form, humps", EI_FAMILY)
def test_ei_undamped_closed_forms(cls, closed_form, humps, vtol):
    wn = 4.0
    amplitudes, periods = closed_form(vtol)
    shaper = cls(wn, vtol=vtol)
    assert_allclose(shaper.amplitudes, amplitudes, atol=1e-6)
    assert_allclose(shaper.times, np.array(periods) * 2 * np.pi / wn,
                    atol=1e-6)
    assert len(shaper.hump_frequencies) == humps
    assert shaper.vtol == vtol and shaper.zeta == 0.0 and shaper.wn == wn


def check_defining_conditions(shaper, wn, zeta, vtol):
    """V <= vtol on the band with humps of vtol where claimed, zeros < 1e-8."""
    grid = np.linspace(0.3, 2.0, 20001) * wn
    vibration = shaper.residual_vibration(grid, zeta)
    low, high = shaper.insensitivity(wn, zeta, vtol=vtol)
    band = (grid >= low) & (grid <= high)
    assert abs(vibration[band].max() - vtol) < 1e-6
    assert vibration[band].max() <= vtol * (1 + 1e-9)
    assert max(shaper.residual_vibration(np.array(shaper.zero_frequencies),
                                         zeta)) < 1e-8
    assert_allclose(shaper.residual_vibration(
        np.array(shaper.hump_frequencies), zeta), vtol, rtol=1e-9)
    # The grid's local maxima inside the band are the claimed humps.
    inner = vibration[1:-1]
    peaks = np.flatnonzero((inner > vibration[:-2]) & (inner > vibration[2:])
                           & band[1:-1]) + 1
    step = grid[1] - grid[0]
    assert_allclose(grid[peaks], shaper.hump_frequencies, atol=2 * step)
    assert low < min(shaper.zero_frequencies)
    assert high > max(shaper.zero_frequencies)
    # Polished: no point of the band above vtol between the grid points.
    for w in grid[peaks]:
        res = minimize_scalar(lambda q: -shaper.residual_vibration(q, zeta),
                              bounds=(w - step, w + step), method="bounded",
                              options={"xatol": 1e-12})
        assert -res.fun <= vtol * (1 + 1e-9)


@pytest.mark.parametrize("zeta", DAMPINGS + [0.35, 0.4, 0.5])
@pytest.mark.parametrize("cls, closed_form, humps", EI_FAMILY)
def test_ei_family_defining_conditions(cls, closed_form, humps, zeta):
    if zeta > max_zeta(cls):
        with pytest.raises(ValueError, match=r"zeta must be in \[0, "):
            cls(2.0, zeta)
        return
    wn, vtol = 2.0, 0.05
    with warnings.catch_warnings():
        warnings.simplefilter("error", cs.ConvergenceWarning)
        shaper = cls(wn, zeta, vtol=vtol)
    assert_allclose(shaper.amplitudes.sum(), 1, rtol=1e-14)
    assert shaper.times[0] == 0 and np.all(shaper.amplitudes > 0)
    check_defining_conditions(shaper, wn, zeta, vtol)
    # The phasor the design uses has the modulus residual_vibration returns.
    w = 1.1 * wn
    value, _ = _vibration_phasor(shaper.amplitudes, shaper.times, w, zeta)
    assert_allclose(abs(value), shaper.residual_vibration(w, zeta),
                    rtol=1e-12)


@pytest.mark.parametrize("cls, closed_form, humps", EI_FAMILY)
def test_ei_family_small_vtol_damped(cls, closed_form, humps):
    zeta = min(0.2, max_zeta(cls))
    shaper = cls(1.0, zeta, vtol=0.01)
    check_defining_conditions(shaper, 1.0, zeta, 0.01)


@pytest.mark.parametrize("vtol", [0.01, 0.02, 0.05])
@pytest.mark.parametrize("zeta", [0.26, 0.28, 0.3])
def test_three_hump_above_switch(zeta, vtol):
    with warnings.catch_warnings():
        warnings.simplefilter("error", cs.ConvergenceWarning)
        shaper = cs.ThreeHumpEI(1.0, zeta, vtol=vtol)
    assert np.all(shaper.amplitudes > 0) and np.all(np.diff(shaper.times) > 0)
    check_defining_conditions(shaper, 1.0, zeta, vtol)
    # The outer upper zero is dropped; the last spacing is that at 0.25.
    assert len(shaper.zero_frequencies) == 3
    at_switch = cs.ThreeHumpEI(1.0, 0.25, vtol=vtol)
    assert len(at_switch.zero_frequencies) == 4
    assert_allclose(np.diff(shaper.times)[-1], np.diff(at_switch.times)[-1],
                    rtol=1e-10)


def test_three_hump_continuous_at_switch():
    at_switch = cs.ThreeHumpEI(1.0, 0.25)
    above = cs.ThreeHumpEI(1.0, 0.25 + 1e-7)
    assert_allclose(above.amplitudes, at_switch.amplitudes, atol=1e-5)
    assert_allclose(above.times, at_switch.times, atol=1e-5)
    assert_allclose(above.hump_frequencies, at_switch.hump_frequencies,
                    atol=1e-5)
    assert_allclose(above.zero_frequencies, at_switch.zero_frequencies[:3],
                    atol=1e-5)


def test_ei_design_point_and_symmetry_breaking():
    ei = cs.EI(1.0, 0.1)
    assert ei.hump_frequencies == (1.0,)
    assert_allclose(ei.residual_vibration(1.0, 0.1), 0.05, rtol=1e-10)
    # With damping the optimum is no longer symmetric.
    assert ei.amplitudes[0] > ei.amplitudes[-1]
    two = cs.TwoHumpEI(1.0, 0.1)
    assert 1.0 in two.zero_frequencies
    assert two.residual_vibration(1.0, 0.1) < 1e-12
    assert 1.0 in cs.ThreeHumpEI(1.0, 0.1).hump_frequencies


def test_vtol_default_from_config():
    ct.set_defaults("shapers", vtol=0.1)
    assert cs.EI(1.0).vtol == 0.1
    cs.reset_defaults()
    assert cs.EI(1.0).vtol == 0.05


@pytest.mark.parametrize("cls, zeta, vtol", [
    (cs.ThreeHumpEI, 0.2, 0.2),      # outside its verified range
    (cs.EI, 0.5, 0.2),               # once stalled at zeta 0.4601
    (cs.TwoHumpEI, 0.3, 0.1),        # once stalled at zeta 0.29
    (cs.TwoHumpEI, 0.25, 0.15),
])
def test_ei_nonconvergence_raises(cls, zeta, vtol):
    # Never an unconverged shaper: a ValueError naming zeta and vtol.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=rf"no {cls.__name__} exists "
                           rf"for zeta={zeta:g} with vtol={vtol:g}"):
            cls(1.0, zeta, vtol=vtol)


@pytest.mark.parametrize("vtol", [1e-8, 1e-4, 0.5, 0.9])
@pytest.mark.parametrize("cls", [cs.EI, cs.TwoHumpEI, cs.ThreeHumpEI])
def test_ei_vtol_range(cls, vtol):
    # EI(1, 0, 1e-8) was an fsolve shape mismatch.
    with pytest.raises(ValueError, match=r"vtol must be in \[0.001, 0.3\]"):
        cls(1.0, 0.0, vtol=vtol)


# The verified ranges the docstrings state: (zeta_max, vtol values).
VERIFIED = {
    cs.EI: [(0.5, [0.01, 0.05, 0.1, 0.15]), (0.45, [0.2])],
    cs.TwoHumpEI: [(0.4, [0.01, 0.05]), (0.25, [0.1]), (0.2, [0.15, 0.2])],
    cs.ThreeHumpEI: [(0.3, [0.01, 0.05]), (0.2, [0.1]), (0.13, [0.2])],
}


@pytest.mark.slow
@pytest.mark.parametrize("cls", list(VERIFIED))
def test_ei_family_verified_range_grid(cls):
    # Every point of the documented range on a grid: converged (no
    # warning, no error), humps equal to vtol, zeros zero.
    for zeta_max, vtols in VERIFIED[cls]:
        for vtol in vtols:
            for zeta in np.linspace(0.0, zeta_max, 6):
                with warnings.catch_warnings():
                    warnings.simplefilter("error")
                    shaper = cls(1.0, zeta, vtol=vtol)
                assert np.all(shaper.amplitudes > 0)
                assert_allclose(shaper.residual_vibration(
                    np.array(shaper.hump_frequencies), zeta), vtol,
                    rtol=1e-9)
                assert max(shaper.residual_vibration(
                    np.array(shaper.zero_frequencies), zeta)) < 1e-9


# -- bad input ---------------------------------------------------------------

ALL_CLASSES = [cs.ZV, cs.ZVD, cs.ZVDD, cs.ZVDDD, cs.ZVDn, cs.MZV,
               cs.TimeDelayFilter, cs.EI, cs.TwoHumpEI, cs.ThreeHumpEI]


@pytest.mark.parametrize("cls", ALL_CLASSES)
def test_bad_wn_and_zeta(cls):
    with pytest.raises(ValueError, match="wn must be > 0"):
        cls(0.0)
    with pytest.raises(ValueError, match="fn must be > 0"):
        cls.from_hz(-1.0)
    with pytest.raises(ValueError, match="wn must be finite"):
        cls(np.nan)
    with pytest.raises(TypeError, match="wn must be a real number"):
        cls("1")
    with pytest.raises(ValueError, match=r"zeta must be in \[0, 1\)"):
        cls(1.0, 1.0)
    with pytest.raises(ValueError, match=r"zeta must be in \[0, 1\)"):
        cls(1.0, -0.1)
    with pytest.raises(ValueError, match="zeta must be finite"):
        cls(1.0, np.nan)
    with pytest.raises(TypeError, match="zeta must be a real number"):
        cls(1.0, None)
    with pytest.raises(TypeError, match="name must be a string"):
        cls(1.0, name=3)


@pytest.mark.parametrize("cls", [cs.EI, cs.TwoHumpEI, cs.ThreeHumpEI])
def test_bad_vtol(cls):
    for bad in (0.0, 1.0, -0.1):
        with pytest.raises(ValueError, match=r"vtol must be in \(0, 1\)"):
            cls(1.0, vtol=bad)
    with pytest.raises(ValueError, match="vtol must be finite"):
        cls(1.0, vtol=np.nan)
    with pytest.raises(TypeError, match="vtol must be a real number"):
        cls(1.0, vtol="0.05")


def test_bad_counts():
    with pytest.raises(ValueError, match="num_derivatives must be >= 0"):
        cs.ZVDn(1.0, num_derivatives=-1)
    with pytest.raises(TypeError, match="num_derivatives must be an integer"):
        cs.ZVDn(1.0, num_derivatives=1.5)
    with pytest.raises(ValueError, match="order must be >= 1"):
        cs.TimeDelayFilter(1.0, order=0)
    with pytest.raises(TypeError, match="order must be an integer"):
        cs.TimeDelayFilter(1.0, order=2.0)
    with pytest.raises(ValueError, match="num must be >= 1"):
        cs.TimeDelayFilter(1.0).cascade(0)


# -- from_plant --------------------------------------------------------------

def two_mode_plant():
    slow = ct.tf([1], [1, 2 * 0.1 * 1.0, 1.0])
    fast = ct.tf([9], [1, 2 * 0.05 * 3.0, 9.0])
    return ct.ss(slow * fast)


def test_from_plant_modes():
    plant = two_mode_plant()
    slow = cs.from_plant(plant)
    assert_allclose([slow.wn, slow.zeta], [1.0, 0.1], rtol=1e-9)
    assert isinstance(slow, cs.ZV)
    fast = cs.from_plant(plant, cs.ZVD, mode=1)
    assert isinstance(fast, cs.ZVD)
    assert_allclose([fast.wn, fast.zeta], [3.0, 0.05], rtol=1e-9)
    ei = cs.EI.from_plant(plant, mode=1, vtol=0.1)
    assert isinstance(ei, cs.EI) and ei.vtol == 0.1
    assert cs.ZVDn.from_plant(plant, num_derivatives=2) == cs.ZVDD(1.0, 0.1)


def test_from_plant_transfer_function_undamped_and_repeated():
    undamped = ct.tf([4], [1, 0, 4])
    zv = cs.ZV.from_plant(undamped)
    assert zv.wn == pytest.approx(2.0) and zv.zeta == 0.0
    # A repeated pole pair (and a real pole) is one mode.
    mode = ct.tf([1], [1, 0.2, 1])
    repeated = mode * mode * ct.tf(1, [1, 5])
    assert len(_modes.underdamped_modes(repeated)) == 1
    assert cs.from_plant(repeated).wn == pytest.approx(1.0, rel=1e-6)


def test_from_plant_discrete():
    plant = ct.c2d(ct.tf([1], [1, 0.2, 1]), 0.1)
    zv = cs.from_plant(plant)
    assert_allclose([zv.wn, zv.zeta], [1.0, 0.1], rtol=1e-9)


def test_from_plant_errors():
    with pytest.raises(ValueError, match="plant has no underdamped mode"):
        cs.from_plant(ct.tf([1], [1, 3, 2]))
    with pytest.raises(ValueError, match=r"mode must be in \[0, 1\]"):
        cs.from_plant(two_mode_plant(), mode=2)
    with pytest.raises(ValueError, match="mode must be >= 0"):
        cs.from_plant(two_mode_plant(), mode=-1)
    with pytest.raises(TypeError, match="mode must be an integer"):
        cs.from_plant(two_mode_plant(), mode=0.0)
    with pytest.raises(TypeError, match="plant must be a control.StateSpace"):
        cs.from_plant([1, 0.2, 1])
    with pytest.raises(TypeError, match="unrecognized keyword"):
        cs.from_plant(two_mode_plant(), Hz=True)
    mimo = ct.tf([[[1], [1]]], [[[1, 0.2, 1], [1, 0.1, 4]]])
    with pytest.raises(ct.ControlMIMONotImplemented, match="StateSpace"):
        cs.from_plant(mimo)


# -- one rule for the modes (control_shapers.plants._poles) -------------------------

def modal_system(modes):
    """A block-diagonal StateSpace with one 2x2 block per (wn, zeta)."""
    blocks = [np.array([[0.0, 1.0], [-wn ** 2, -2 * zeta * wn]])
              for wn, zeta in modes]
    n = 2 * len(blocks)
    A = np.zeros((n, n))
    for i, block in enumerate(blocks):
        A[2 * i:2 * i + 2, 2 * i:2 * i + 2] = block
    return ct.ss(A, np.ones((n, 1)), np.ones((1, n)), 0)


@settings(deadline=None, max_examples=30)
@given(st.lists(st.tuples(st.floats(0.1, 50.0), st.floats(0.0, 0.9)),
                min_size=1, max_size=4),
       st.randoms(use_true_random=False))
def test_modes_of_a_system_are_its_blocks(modes, rng):
    # Modes at least 1 % apart in wn: distinct, never merged.
    assume(np.all(np.diff(np.log(sorted(wn for wn, _ in modes))) > 0.01))
    sys = modal_system(modes)
    found = _modes.underdamped_modes(sys)
    assert_allclose(found, sorted(modes), rtol=1e-8, atol=1e-10)
    # The same modes from the poles alone, in any order.
    poles = list(ct.poles(sys))
    rng.shuffle(poles)
    upper = _modes.oscillatory_poles(poles)
    assert_allclose([(abs(p), -p.real / abs(p)) for p in upper], found,
                    rtol=1e-12, atol=1e-14)
    for i, (wn, zeta) in enumerate(found):
        zv = cs.from_plant(sys, mode=i)
        assert (zv.wn, zv.zeta) == (wn, zeta)


def test_modes_equal_frequency_ordered_by_damping():
    # |-3 + 4j| = |-4 + 3j| = 5 exactly: the tie is broken by zeta (0.6
    # before 0.8) whatever the order of the poles.
    for poles in ([-4 + 3j, -3 + 4j], [-3 + 4j, -4 + 3j, -4 - 3j]):
        assert_array_equal(_modes.oscillatory_poles(poles), [-3 + 4j, -4 + 3j])


def test_modes_near_duplicates_keep_first():
    p = -0.1 + 1j
    near = p * (1 + 5e-6)          # within 1e-5 |s|: the same mode
    far = p * (1 + 5e-5)
    assert_array_equal(_modes.oscillatory_poles([near, p]), [p])
    assert _modes.oscillatory_poles([p, far]).size == 2
    # Rounding-size imaginary parts are real poles.
    assert _modes.oscillatory_poles([-2 + 1e-10j, -2 - 1e-10j]).size == 0


def test_from_plant_unstable_mode_raises():
    # Before the single rule from_plant clipped zeta to 0 and designed a ZV
    # for an undamped mode of a plant that has none.
    unstable = ct.tf([1], [1, -0.2, 1])
    (wn, zeta), = _modes.underdamped_modes(unstable)
    assert wn == pytest.approx(1.0) and zeta == pytest.approx(-0.1)
    with pytest.raises(ValueError, match="mode 0 of the plant is unstable"):
        cs.from_plant(unstable)


def test_from_plant_marginal_rounding_is_undamped():
    # Eigenvalues 1e-15 +- 1j: rounding of an undamped mode, zeta = +0.0.
    sys = ct.ss([[1e-15, 1.0], [-1.0, 1e-15]], [[0.0], [1.0]], [[1.0, 0.0]],
                0)
    (wn, zeta), = _modes.underdamped_modes(sys)
    assert zeta == 0.0 and np.copysign(1.0, zeta) == 1.0
    assert cs.from_plant(sys) == cs.ZV(wn)


def test_from_plant_integrator_no_warning():
    # ct.damp divides 0 by 0 for a pole at s = 0 (a RuntimeWarning before).
    plant = ct.tf([1], [1, 0.2, 1]) * ct.tf([1], [1, 0, 0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        zv = cs.from_plant(plant)
    assert_allclose([zv.wn, zv.zeta], [1.0, 0.1], rtol=1e-9)


def test_discrete_negative_real_pole_is_not_a_mode():
    # z = -0.5 maps to log(0.5)/dt + j pi/dt but has no conjugate partner:
    # no mode for from_plant (as before) nor for from_poles (which took it
    # for a mode at the Nyquist frequency before and found no filter).
    plant = ct.c2d(ct.tf([1], [1, 0.2, 1]), 0.1) * ct.tf([1], [1, 0.5], 0.1)
    (wn, zeta), = _modes.underdamped_modes(plant)
    assert_allclose([wn, zeta], [1.0, 0.1], rtol=1e-9)
    assert cs.from_plant(plant) == cs.ZV(wn, zeta)
    tdf = cs.from_poles(plant)
    assert_allclose(tdf.wn, [wn], rtol=1e-12)
    assert_allclose(tdf.zeta, [zeta], rtol=1e-12)


# -- the package layout -------------------------------------------------------

FAMILY_MODULES = [zv_module, ei_module, plant_modes_module, unity_module,
                  insensitive_module, multimode_module]
PACKAGE_DIR = pathlib.Path(families.__file__).parent


def test_families_all_is_built_from_its_modules():
    names = [n for m in FAMILY_MODULES for n in m.__all__]
    assert families.__all__ == names and len(set(names)) == len(names)
    assert set(names) <= set(cs.__all__)
    for module in FAMILY_MODULES:
        for name in module.__all__:
            obj = getattr(module, name)
            assert obj.__module__ == module.__name__, name
            assert getattr(families, name) is obj is getattr(cs, name)
    # Every public top-level definition of a module is in its __all__.
    for module in FAMILY_MODULES:
        defined = {n for n, v in vars(module).items() if not n.startswith("_")
                   and getattr(v, "__module__", None) == module.__name__}
        assert defined == set(module.__all__), module.__name__


def module_imports(path):
    """The module-level imports of `path` and whether any is in a function."""
    tree = ast.parse(path.read_text())
    top = [node for node in tree.body
           if isinstance(node, (ast.Import, ast.ImportFrom))]
    nested = [node for node in ast.walk(tree)
              if isinstance(node, (ast.Import, ast.ImportFrom))
              and node not in top]
    return top, nested


def test_old_import_paths():
    # ``from control_shapers.families import X`` for every name of the
    # former module.
    names = ["ZV", "ZVD", "ZVDD", "ZVDDD", "ZVDn", "MZV", "TimeDelayFilter",
             "EI", "TwoHumpEI", "ThreeHumpEI", "from_plant", "UMZV", "UMZVD",
             "SI", "from_poles", "MultiModeFilter"]
    assert sorted(families.__all__) == sorted(names)
    for name in names:
        assert getattr(families, name) is getattr(cs, name)
