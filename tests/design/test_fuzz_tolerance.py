"""Fuzz of SI, the tolerance designers and the modal helpers.

Laws checked here with numpy: an SI / shortest-filter / tolerance design
keeps ``V <= vtol`` (the closed form written out in fuzzlib) on a grid of
its band or points and sums to 1; ``ringing_modes`` returns the ``|s|`` and
``-Re s / |s|`` of the plant's oscillatory poles; ``modal_weight`` is
symmetric positive semidefinite; ``mode_samples`` are the poles of the
plant at each sample.
"""

import math

import control as ct
import numpy as np
import pytest
from fuzzlib import (
    bad_scalars,
    bad_vectors,
    call,
    fuzz_settings,
    scalars,
    vibration,
)
from hypothesis import example, given
from hypothesis import strategies as st

import control_shapers as cs

SI_NAMES = ("wn_range", "zeta", "vtol", "num_impulses", "max_impulses",
            "wn_points", "zeta_points", "name")


@fuzz_settings(12)
@example(low=0.8, high=1.2, zeta=0.05, vtol=0.05)
@given(low=scalars(0.5, 1.0), high=scalars(1.05, 1.6),
       zeta=st.one_of(st.just(0.0), scalars(0, 0.2)),
       vtol=st.one_of(st.none(), scalars(0.02, 0.15)))
def test_si(low, high, zeta, vtol):
    out = call(cs.SI, (low, high), zeta, vtol=vtol, names=SI_NAMES)
    if not out.ok:
        return
    s = out.value
    v = 0.05 if vtol is None else float(vtol)
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-9)
    assert np.all(s.amplitudes >= -1e-10)
    if s.success:
        w = np.linspace(float(low), float(high), 301)
        V = [vibration(s.amplitudes, s.times, x, float(zeta)) for x in w]
        assert max(V) <= v * (1 + 1e-5)
    else:
        assert cs.ConvergenceWarning in out.warnings


@fuzz_settings(12)
@example(points=[0.9, 1.0, 1.1], zeta=0.05, vtol=0.05)
@given(points=st.one_of(st.lists(st.floats(0.5, 2), min_size=1, max_size=5),
                        bad_vectors()),
       zeta=st.one_of(st.just(0.0), scalars(0, 0.2)),
       vtol=st.one_of(st.none(), scalars(0.02, 0.15)))
def test_shortest_filter(points, zeta, vtol):
    # Nested lists are one list of points per mode (documented), checked
    # by test_shortest_filter_nested_points.
    if isinstance(points, list) and any(isinstance(p, list) for p in points):
        return
    out = call(cs.shortest_filter, points, zeta, vtol=vtol, names=SI_NAMES)
    if not out.ok:
        return
    s = out.value.shaper
    v = 0.05 if vtol is None else float(vtol)
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-9)
    if out.value.success:
        for w in np.asarray(points, float).ravel():
            assert vibration(s.amplitudes, s.times, w, float(zeta)) <= v * (
                1 + 1e-5)


PLANTS = {
    "one": lambda: ct.tf([1.0], [1, 0.1, 1]),
    "two": lambda: ct.tf([1.0], [1, 0.04, 1]) * ct.tf([16.0], [1, 0.4, 16.0]),
    "damped": lambda: ct.tf([1.0], [1, 1.8, 1]),
    "rigid": lambda: ct.tf([1.0], [1, 0.1, 0]),
    "unstable": lambda: ct.tf([1.0], [1, -0.1, 1]),
    "string": lambda: "sys",
}


@fuzz_settings(30)
@example(kind="two", modes=None, zeta_max=None, band=None)
@given(kind=st.sampled_from(sorted(PLANTS)),
       modes=st.one_of(st.none(), st.integers(-1, 2), st.just([0, 1]),
                       bad_scalars()),
       zeta_max=st.one_of(st.none(), scalars(0, 1)),
       band=st.one_of(st.none(), st.just((0.5, 2.0)), bad_vectors(2)))
def test_ringing_modes_and_weight(kind, modes, zeta_max, band):
    sys = PLANTS[kind]()
    names = ("sys", "modes", "zeta_max", "omega_band", "plant")
    out = call(cs.ringing_modes, sys, modes=modes, zeta_max=zeta_max,
               omega_band=band, names=names)
    if out.ok:
        wn, zeta = out.value
        poles = ct.poles(sys)
        osc = sorted((abs(p), -p.real / abs(p)) for p in poles if p.imag > 0)
        for w, z in zip(wn, zeta):
            assert any(abs(w - a) < 1e-9 * a and abs(z - b) < 1e-9
                       for a, b in osc)
    Q = call(cs.modal_weight, sys, modes=modes, zeta_max=zeta_max,
             omega_band=band, names=names)
    if Q.ok:
        q = np.asarray(Q.value)
        assert np.all(np.isfinite(q)) and np.allclose(q, q.T)
        assert np.linalg.eigvalsh(0.5 * (q + q.T)).min() >= -1e-9 * max(
            1.0, np.abs(q).max())


PLANT = cs.UncertainPlant(
    lambda k: cs.MechanicalSystem(np.ones_like(k), 0.2 * np.ones_like(k), k,
                                  k), {"k": (0.7, 1.3)}, nominal={"k": 1.0},
    vectorized=True)


@fuzz_settings(20)
@example(params=[0.7, 1.0, 1.3], modes=None)
@given(params=st.one_of(st.none(), st.lists(st.floats(0.7, 1.3), min_size=1,
                                            max_size=4), bad_vectors()),
       modes=st.one_of(st.none(), st.integers(-1, 2), bad_scalars()))
def test_mode_samples(params, modes):
    out = call(cs.mode_samples, PLANT, params, modes,
               names=("plant", "params", "modes"))
    if not out.ok:
        return
    wn, zeta = out.value
    k = (np.array([1.0]) if params is None
         else np.asarray(params, float).reshape(-1))
    # m = 1, c = 0.2: wn = sqrt(k), zeta = 0.1 / sqrt(k).
    assert np.allclose(np.ravel(wn), np.sqrt(k), rtol=1e-9)
    assert np.allclose(np.ravel(zeta), 0.1 / np.sqrt(k), rtol=1e-9)


@pytest.mark.slow
@fuzz_settings(4)
@example(vtol=0.05, grid=5)
@given(vtol=st.one_of(st.none(), scalars(0.02, 0.2)),
       grid=st.one_of(st.integers(-1, 5), bad_scalars()))
def test_tolerance_design(vtol, grid):
    out = call(cs.tolerance_design, PLANT, vtol=vtol, grid=grid,
               names=("plant", "vtol", "grid", "modes", "num"))
    if not out.ok:
        return
    s = out.value.shaper
    v = 0.05 if vtol is None else float(vtol)
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-9)
    if out.value.success:
        for k in np.linspace(0.7, 1.3, 121):
            assert vibration(s.amplitudes, s.times, math.sqrt(k),
                             0.1 / math.sqrt(k)) <= v * (1 + 1e-4)


@fuzz_settings(20)
@example(Q=None, target=None)
@given(Q=st.one_of(st.none(), st.just("output"), st.just(np.eye(2)),
                   st.just(-np.eye(2)), st.just("x"), bad_vectors(2)),
       target=st.one_of(st.none(), st.just([1.0, 0.0]), bad_vectors(2)))
def test_residual_model(Q, target):
    sys = PLANTS["one"]()
    out = call(cs.residual_model, sys, Q=Q, target=target,
               names=("plant", "Q", "target"))
    if not out.ok:
        return
    A, B, Qm, xf, scaled = out.value
    ss = ct.ss(sys)
    assert np.allclose(A, ss.A) and np.allclose(np.ravel(B), np.ravel(ss.B))
    assert np.allclose(Qm, np.asarray(Qm).T)
    assert np.linalg.eigvalsh(Qm).min() >= -1e-9
    if target is None:
        assert scaled and np.allclose(xf, -np.linalg.solve(ss.A, np.ravel(
            ss.B)))


def test_compare_shapers_plot():
    result = cs.compare_shapers([((1.8, 2.2), 0.02)])
    out = call(cs.compare_shapers_plot, result, names=("result",))
    assert out.ok and isinstance(out.value, ct.ControlPlot)
    assert not call(cs.compare_shapers_plot, "result", names=("result",)).ok


@pytest.mark.slow
def test_shortest_filter_nested_points():
    # Not a finding: "a sequence of 1-D arrays (one per mode, any
    # lengths)" is documented; [[1], [2, 3]] is one mode at 1 rad/s and
    # one sampled at 2 and 3 rad/s, each held to vtol.
    out = call(cs.shortest_filter, [[1.0], [2.0, 3.0]], names=("wn_points",))
    assert out.ok
    assert out.value.success and out.value.worst_vibration.shape == (2,)
    s = out.value.shaper
    for w in (1.0, 2.0, 3.0):
        assert vibration(s.amplitudes, s.times, w, 0.0) <= 0.05 * (1 + 1e-5)


@pytest.mark.parametrize("params", [[-1e300], ["a", "b"], [], [5.0]])
def test_mode_samples_bad_params(params):
    out = call(cs.mode_samples, PLANT, params, names=("params",))
    assert not out.ok
