"""Shapers on hostile input: no silent wrong number, no
internal error (digitize, merging, pickling, argument checks, from_plant,
residual_vibration's memory)."""

import copy
import multiprocessing
import pickle
import warnings
from concurrent.futures import ProcessPoolExecutor

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import control_shapers as cs
from control_shapers.shapers import _impulses

# -- item 1: digitize with a coarse dt ------------------------------------


@pytest.mark.parametrize("make, dt", [
    (lambda: cs.ZV(1, 0.1), 10.0),     # summed to 0.819, V = 0.184
    (lambda: cs.ZV(1, 0.1), 5.0),      # V = 1.0
    (lambda: cs.ZVD(1, 0.1), 10.0),    # all zeros
    (lambda: cs.ZV(1), 11.78),         # [-2.5, 3.255]
    (lambda: cs.ZV(1), np.pi),         # exactly at the Nyquist frequency
])
def test_digitize_refuses_a_dt_above_nyquist(make, dt):
    shaper = make()
    wd = shaper.design_poles[0].imag
    with pytest.raises(ValueError, match=rf"too coarse.*use dt < pi/wd = "
                       rf"{np.pi / wd:.4g} s"):
        shaper.digitize(dt)
    # The other methods keep their promise (DC gain) at any dt.
    for method in ("nearest", "linear"):
        out = shaper.digitize(dt, method)
        assert_allclose(out.amplitudes.sum(), 1.0, rtol=1e-14)
        assert_allclose(out.times / dt, np.rint(out.times / dt), atol=1e-9)


@settings(deadline=None, max_examples=50)
@given(wn=st.floats(0.1, 100.0), zeta=st.floats(0.0, 0.6),
       fraction=st.floats(0.02, 0.98), n=st.integers(0, 2))
def test_digitize_split_keeps_dc_and_zero_below_nyquist(wn, zeta, fraction,
                                                        n):
    # The docstring's promise, for every dt below pi / wd.
    shaper = cs.ZVDn(wn, zeta, num_derivatives=n)
    wd = wn * np.sqrt(1 - zeta ** 2)
    dt = fraction * np.pi / wd
    out = shaper.digitize(dt)
    assert_allclose(out.amplitudes.sum(), 1.0, rtol=1e-12)
    assert out.residual_vibration(wn, zeta) < 1e-9
    assert_allclose(out.times / dt, np.rint(out.times / dt), atol=1e-9)
    # Every split sample of one undamped mode is positive.
    if zeta == 0:
        assert np.all(out.amplitudes > -1e-12)


def test_digitize_documents_what_it_does_not_keep():
    # EI's hump is kept only approximately (the docstring's example): the
    # design_poles docstring no longer claims vtol is kept.
    ei = cs.EI.from_hz(45.0, 0.05)
    out = ei.digitize(1e-3)
    w = 2 * np.pi * 45.0
    assert round(float(out.residual_vibration(w, 0.05)), 4) == 0.0493
    assert "vtol`` for EI" not in type(ei).design_poles.__doc__
    assert_allclose(out.amplitudes.sum(), 1.0, rtol=1e-14)


# -- item 4: very fast modes, merging ---------------------------------------

@pytest.mark.parametrize("wn", [1e13, 1e30, 1e-30])
def test_fast_and_slow_modes_keep_their_impulses(wn):
    zv = cs.ZV(wn)
    assert len(zv) == 2
    assert zv.residual_vibration(wn) < 1e-12
    assert len(cs.ZVD(wn, 0.1)) == 3


def test_merging_does_not_chain():
    # 2001 impulses 0.9e-12 s apart became one.
    times = np.arange(2001) * 0.9e-12
    assert len(cs.Shaper(np.ones(2001), times)) == 2001
    # Times within 1e-12 relative of a cluster's first time are one...
    s = cs.Shaper([1.0, 1.0, 1.0], [0.0, 3.0, 3.0 * (1 + 5e-13)])
    assert len(s) == 2 and s.amplitudes[1] == 2.0
    # ...but a run spaced just under the tolerance is cut, not swallowed.
    tol = 1e-12 * 10.0
    run = 5.0 + np.arange(6) * 0.6 * tol
    s = cs.Shaper(np.ones(7), np.append(run, 10.0))
    assert 2 < len(s) < 7
    assert_allclose(s.amplitudes.sum(), 7.0)


@settings(deadline=None, max_examples=40)
@given(st.floats(-13, 13), st.integers(0, 10 ** 6))
def test_merging_is_scale_invariant(exponent, seed):
    rng = np.random.default_rng(seed)
    times = np.sort(rng.uniform(0, 1, 8))
    amps = rng.normal(size=8)
    scaled = cs.Shaper(amps, times * 10.0 ** exponent)
    assert len(scaled) == len(cs.Shaper(amps, times)) == 8


# -- item 8: unpickled shapers are read-only -------------------------------

@pytest.mark.parametrize("shaper", [
    cs.Shaper([0.5, 0.5], [0.0, 1.0]), cs.ZV(1.0, 0.1), cs.EI(1.0),
    cs.ZV(1.0) * cs.ZV(3.0), cs.UMZV(1.0)], ids=["plain", "ZV", "EI",
                                                 "cascade", "UMZV"])
def test_copies_are_read_only(shaper):
    for back in (pickle.loads(pickle.dumps(shaper)), copy.deepcopy(shaper),
                 copy.copy(shaper)):
        assert type(back) is type(shaper) and back == shaper
        for array in (back.amplitudes, back.times, back._amplitudes,
                      back._times, back._zeros_at):
            with pytest.raises(ValueError, match="read-only"):
                array[0] = 5.0
    # The original is untouched by its copies.
    assert shaper.amplitudes[0] != 5.0


def test_shapers_from_a_process_pool_are_read_only():
    # The same through a process pool (pickled both ways).
    # fork where available: a spawned worker re-imports everything (5 s).
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context(
        "fork" if "fork" in methods else "spawn")
    with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
        back = pool.submit(cs.ZV, 1.0, 0.1).result()
    assert back == cs.ZV(1.0, 0.1) and back.wn == 1.0
    with pytest.raises(ValueError, match="read-only"):
        back.amplitudes[0] = 5.0


# -- item 10: inputs that must be refused -----------------------------------

@pytest.mark.parametrize("amplitudes", [[True, 1], [1.0, np.True_],
                                        np.array([True, False])])
def test_booleans_are_not_amplitudes(amplitudes):
    with pytest.raises(TypeError, match="amplitudes must be real numbers, "
                       "not booleans"):
        cs.Shaper(amplitudes, [0.0, 1.0])
    with pytest.raises(TypeError, match="times must be real numbers"):
        cs.Shaper([0.5, 0.5], amplitudes)


CONSTRUCTORS = [cs.ZV, cs.ZVD, cs.ZVDD, cs.ZVDDD, cs.ZVDn, cs.MZV,
                cs.TimeDelayFilter, cs.EI, cs.TwoHumpEI, cs.ThreeHumpEI,
                cs.UMZV, cs.UMZVD]


@pytest.mark.parametrize("cls", CONSTRUCTORS)
def test_constructor_arguments_are_checked(cls):
    # Frequencies are rad/s: no constructor takes a hertz flag.
    with pytest.raises(TypeError, match="Hz"):
        cls(1.0, Hz="no")
    for wn in (1e300, 1e-300, 1e101):
        with pytest.raises(ValueError, match=r"wn must be in \[1e-100, "
                           r"1e\+100\] rad/s"):
            cls(wn)
    for wn in (np.nan, np.inf):
        with pytest.raises(ValueError, match="wn must be finite"):
            cls(wn)
    for zeta in (np.nan, np.inf, -1e-300, 1.0):
        with pytest.raises(ValueError, match="zeta must be"):
            cls(1.0, zeta)
    with pytest.raises(TypeError, match="unrecognized keyword"):
        cls.from_hz(1.0, Hz=True)


@pytest.mark.parametrize("cls", [cs.EI, cs.TwoHumpEI, cs.ThreeHumpEI])
@pytest.mark.parametrize("vtol", [np.nan, np.inf, 0.0, 1e-300, 1.5])
def test_vtol_is_checked(cls, vtol):
    with pytest.raises(ValueError, match="vtol must be"):
        cls(1.0, 0.0, vtol=vtol)


@pytest.mark.parametrize("cls", CONSTRUCTORS)
def test_from_hz_is_the_constructor_at_2_pi_fn(cls):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        new = cls.from_hz(1.5)
    assert type(new) is cls and new == cls(2 * np.pi * 1.5)
    assert new.wn == pytest.approx(2 * np.pi * 1.5, rel=1e-15)
    with pytest.raises(TypeError, match="Hz"):
        cls(1.5, Hz=True)


def test_si_from_hz():
    new = cs.SI.from_hz((0.9, 1.1))
    assert new == cs.SI((2 * np.pi * 0.9, 2 * np.pi * 1.1))
    assert_allclose(new.wn_range, (2 * np.pi * 0.9, 2 * np.pi * 1.1))
    with pytest.raises(TypeError, match="Hz"):
        cs.SI((0.9, 1.1), Hz=True)
    with pytest.raises(TypeError, match="unrecognized keyword"):
        cs.SI.from_hz((0.9, 1.1), Hz=True)
    with pytest.raises(ValueError, match="wn_range must lie in"):
        cs.SI((1e-200, 1.0))


# -- item 3: from_plant on a mode it cannot shape ---------------------------

def test_from_plant_refuses_unstable_and_cancelled_modes():
    with pytest.raises(ValueError, match=r"unstable .*damping ratio -0.1"):
        cs.from_plant(ct.tf([1], [1, -0.2, 1]))
    mode = ct.tf([1, 0.2, 1], [1, 0.2, 1]) * ct.tf([1], [1, 1])
    for sys in (mode, ct.ss(mode)):
        with pytest.raises(ValueError, match="cancelled by a zero"):
            cs.from_plant(sys)
    # A zero 1e-9 relative away still cancels; 1e-3 does not.
    near = ct.tf([1, 0.2, 1 + 1e-9], [1, 0.2, 1]) * ct.tf([1], [1, 1])
    with pytest.raises(ValueError, match="cancelled by a zero"):
        cs.from_plant(near)
    far = ct.tf([1, 0.2, 1.003], [1, 0.2, 1]) * ct.tf([1], [1, 1])
    assert cs.from_plant(far).wn == pytest.approx(1.0)
    # Discrete time: the zeros are mapped as the poles are.
    with pytest.raises(ValueError, match="cancelled by a zero"):
        cs.from_plant(ct.sample_system(ct.ss(mode), 0.1))
    with pytest.raises(ValueError, match="mode must be >= 0"):
        cs.from_plant(ct.tf([1], [1, 0.2, 1]), mode=-1)


# -- residual_vibration's memory ------------------

def test_residual_vibration_is_chunked(monkeypatch):
    rng = np.random.default_rng(3)
    shaper = cs.Shaper(rng.uniform(size=300), rng.uniform(0, 10, 300))
    w = np.linspace(0.1, 10, 500).reshape(50, 10)
    whole = shaper.residual_vibration(w, 0.05)
    monkeypatch.setattr(_impulses, "_CHUNK_ELEMENTS", 1000)
    monkeypatch.setattr(cs.shapers.shaper, "_CHUNK_ELEMENTS", 1000)
    chunked = shaper.residual_vibration(w, 0.05)
    assert chunked.shape == (50, 10)
    assert_allclose(chunked, whole, rtol=1e-13)
    assert_allclose(shaper(1j * w), np.exp(-1j * w[..., None]
                                           * shaper.times) @ shaper.amplitudes,
                    rtol=1e-12)
    # Frequencies are rad/s: none of these takes a hertz flag.
    with pytest.raises(TypeError, match="Hz"):
        shaper.residual_vibration(1.0, Hz=True)
    with pytest.raises(TypeError, match="Hz"):
        cs.ZV(1.0).insensitivity(1.0, Hz=True)
    with pytest.raises(TypeError, match="Hz"):
        cs.ZV(1.0).digitize(0.1, wn=1.0, Hz=True)
    with pytest.raises(TypeError, match="Hz"):
        cs.digitize_residuals(cs.ZV(1.0), 0.1, wn=1.0, Hz=True)


# -- digitize_residuals' messages --------------------------------------------

def test_digitize_residuals_messages():
    # ZV * ZV has one design mode (it said "no design mode").
    report = cs.digitize_residuals(cs.ZV(1.0) * cs.ZV(1.0), 0.1)
    assert report["split"] < 1e-12
    assert set(report) == {"continuous", "nearest", "linear", "split"}
    # One method as a string is one method, not its letters.
    assert set(cs.digitize_residuals(cs.ZV(1.0), 0.1, methods="split")) \
        == {"continuous", "split"}
    with pytest.raises(ValueError, match="methods must be among"):
        cs.digitize_residuals(cs.ZV(1.0), 0.1, methods=["round"])
    with pytest.raises(ValueError, match=r"2 design modes \(wn = 1, 3"):
        cs.digitize_residuals(cs.ZV(1.0) * cs.ZV(3.0), 0.1)
    with pytest.raises(ValueError, match="no design mode"):
        cs.digitize_residuals(cs.Shaper([1.0], [0.0]), 0.1)
