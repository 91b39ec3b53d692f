"""Fuzz of simulation, plots, analysis, sweeps, identification and the
modes-to-shaper functions.

Laws checked here: a shaped step into ``w**2 / (s**2 + 2 zeta w s + w**2)``
is the sum of analytic step responses ``A_i s(t - T_i)``; the measured
residual vibration of such a response is the closed form; Monte Carlo
costs are the residual energies at the samples and its percentiles are
numpy's; sweeps equal the serial map; identified modes are the simulated
ones; an SI-from-modes shaper keeps ``V <= vtol`` over every interval.
"""

import math
from concurrent.futures import ThreadPoolExecutor

import control as ct
import matplotlib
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

matplotlib.use("Agg")

W, Z = 1.0, 0.1
MODE = ct.tf([W * W], [1, 2 * Z * W, W * W], name="mode")
ZV = cs.ZV(W, Z)
SHAPERS = {"ZV": ZV, "ZVD": cs.ZVD(W, Z), "EI": cs.EI(W, Z),
           "plain": cs.Shaper([0.3, 0.7], [0.0, 1.3])}
PLANT = cs.UncertainPlant(
    lambda k: cs.MechanicalSystem(np.ones_like(k), 0.2 * np.ones_like(k), k,
                                  k), {"k": (0.7, 1.3)}, nominal={"k": 1.0},
    vectorized=True)


def step_response(t, w=W, z=Z):
    """Analytic unit-step response of the mode (0 before t = 0)."""
    t = np.asarray(t, float)
    wd = w * math.sqrt(1 - z * z)
    tp = np.maximum(t, 0.0)
    y = 1 - np.exp(-z * w * tp) * (np.cos(wd * tp)
                                   + z / math.sqrt(1 - z * z) * np.sin(wd * tp))
    return np.where(t >= 0, y, 0.0)


def shaped_reference(shaper, t):
    return sum(a * step_response(t - ti)
               for a, ti in zip(shaper.amplitudes, shaper.times))


# -- simulation ---------------------------------------------------------------
TIMEPTS = {
    "none": None, "grid": np.arange(0, 20, 0.01), "coarse": np.arange(0, 20, 3.0),
    "unsorted": np.arange(0, 20, 0.01)[::-1], "short": np.array([0.0]),
    "nan": np.r_[0.0, np.nan, 1.0], "strings": ["a", "b"], "empty": np.zeros(0),
    "2d": np.zeros((3, 3)),
}


@fuzz_settings(30)
@example(shaper="plain", timepts="grid", method="zoh", sys="mode")
@example(shaper="ZV", timepts="none", method="zoh", sys="mode")
@given(shaper=st.sampled_from(sorted(SHAPERS)),
       timepts=st.sampled_from(sorted(TIMEPTS)),
       method=st.sampled_from(["zoh", "linear", "x", None]),
       sys=st.sampled_from(["mode", "string", "mimo tf", "static"]))
def test_shaped_response(shaper, timepts, method, sys):
    s = SHAPERS[shaper]
    plant = {"mode": MODE, "string": "sys", "static": ct.tf([2.0], [1.0]),
             "mimo tf": ct.tf([[[1], [1]]], [[[1, .1, 1], [1, .2, 4]]])}[sys]
    out = call(cs.shaped_response, plant, s, TIMEPTS[timepts], method=method,
               names=("plant", "shaper", "timepts", "method", "inputs"))
    if not out.ok:
        return
    assert sys in ("mode", "static") and timepts in ("none", "grid", "coarse")
    resp = out.value
    t = np.asarray(resp.time)
    y = np.asarray(resp.outputs).reshape(-1)
    assert np.all(np.isfinite(y)) and np.all(np.diff(t) > 0)
    if sys == "mode" and method == "zoh":
        # ZOH puts the impulse times on the grid: exact (where they are).
        grid_ok = np.allclose(np.round(s.times / (t[1] - t[0])) * (t[1] - t[0]),
                              s.times, atol=1e-9)
        if grid_ok:
            assert np.allclose(y, shaped_reference(s, t), atol=1e-8)


@fuzz_settings(25)
@example(shaper="plain", wn=W, zeta=Z, after=None, output=0)
@example(shaper="ZVD", wn=W, zeta=Z, after=None, output=0)
@given(shaper=st.sampled_from(sorted(SHAPERS)),
       wn=st.one_of(st.just(W), bad_scalars()),
       zeta=st.one_of(st.just(Z), scalars(0, 0.5)),
       after=st.one_of(st.none(), scalars(0, 10)),
       output=st.one_of(st.just(0), st.integers(-1, 2), bad_scalars()))
def test_measured_residual_vibration(shaper, wn, zeta, after, output):
    s = SHAPERS[shaper]
    resp = cs.shaped_response(MODE, s, np.arange(0, 40, 0.01))
    out = call(cs.measured_residual_vibration, resp, wn, zeta, after=after,
               output=output, names=("response", "wn", "zeta", "after",
                                     "output"))
    if not out.ok:
        return
    assert math.isfinite(out.value) and out.value >= 0
    if wn == W and zeta == Z and output == 0:
        assert out.value == pytest.approx(
            vibration(s.amplitudes, s.times, W, Z), abs=1e-6)


def test_measured_residual_vibration_poor_fit():
    # A closed loop whose other poles spoil the fit.
    sys = ct.feedback(MODE * ct.tf([5], [1, 0.5]), 1)
    resp = cs.shaped_response(sys, ZV, np.arange(0, 40, 0.01))
    out = call(cs.measured_residual_vibration, resp, W, Z,
               names=("response", "wn", "zeta"))
    assert not out.ok or out.warnings


@fuzz_settings(20)
@given(samples=st.one_of(st.integers(-1, 40), bad_scalars()),
       tail=st.one_of(st.just(0.0), scalars(0, 10)),
       profile=st.sampled_from(["ok", "string", "shaper"]))
def test_bangbang_response(samples, tail, profile):
    prof = {"ok": cs.BangBang([1.0, 2.0], 3.0), "string": "profile",
            "shaper": ZV}[profile]
    out = call(cs.bangbang_response, MODE, prof, samples_per_segment=samples,
               tail=tail, names=("plant", "profile", "samples_per_segment",
                                 "tail"))
    if not out.ok:
        return
    assert profile == "ok"
    t = np.asarray(out.value.time)
    y = np.asarray(out.value.outputs).reshape(-1)
    shaper = prof.to_shaper()
    assert t[-1] == pytest.approx(3.0 + float(tail))
    assert np.allclose(y, shaped_reference(shaper, t), atol=1e-8)


# -- plots ---------------------------------------------------------------------
AX_VALUES = [None, "x", 5]
LABELS = [None, "a", 5, ["a"], ["a", "b", "c"]]
TITLES = [None, False, "t", 5]


def draw(name, ax, label, title):
    mc = cs.monte_carlo(PLANT, [ZV], num=64, seed=0)
    resp = cs.shaped_response(MODE, ZV)
    data = cs.residual_response([ZV], PLANT, num=9)
    calls = {
        "impulse": lambda: cs.impulse_plot([ZV], ax=ax, label=label,
                                           title=title),
        "vibration": lambda: cs.residual_vibration_plot(
            cs.residual_vibration_response([ZV], W, Z), ax=ax, label=label,
            title=title),
        "response": lambda: cs.shaped_response_plot(resp, ax=ax, label=label,
                                                    title=title),
        "residual": lambda: cs.residual_response_plot(data, ax=ax, label=label,
                                                      title=title),
        "profile": lambda: cs.profile_plot(
            cs.profile_response(cs.BangBang([1.0], 2.0)), ax=ax,
            label=label, title=title),
        "monte carlo": lambda: cs.monte_carlo_plot(mc, ax=ax, label=label,
                                                   title=title),
    }
    return call(calls[name], names=("ax", "label", "title"))


@fuzz_settings(30)
@given(name=st.sampled_from(["impulse", "vibration", "response", "residual",
                             "profile", "monte carlo"]),
       ax=st.sampled_from(AX_VALUES), label=st.sampled_from(LABELS),
       title=st.sampled_from(TITLES))
def test_plots(name, ax, label, title):
    out = draw(name, ax, label, title)
    if not out.ok:
        return
    assert ax is None
    assert label is None or isinstance(label, str) or (
        isinstance(label, list) and len(label) == 1)
    assert title is None or title is False or isinstance(title, str)
    assert isinstance(out.value, ct.ControlPlot)
    assert sum(len(a.get_lines()) + len(a.collections) + len(a.patches)
               for a in out.value.axes.ravel()) >= 1


@pytest.mark.parametrize("name, ax, label", [
    ("impulse", "x", None), ("vibration", 5, None), ("impulse", None, 5),
    ("profile", None, 5)])
def test_plot_bad_ax_label(name, ax, label):
    assert not draw(name, ax, label, None).ok


@pytest.mark.parametrize("kwargs", [{"num": math.nan}, {"num": 1.5},
                                    {"kind": "vibration", "mode": math.nan}])
def test_residual_response_bad_num_mode(kwargs):
    out = call(cs.residual_response, [ZV], PLANT, names=("num", "mode"),
               **kwargs)
    assert not out.ok


# -- analysis and sweeps ---------------------------------------------------------
@fuzz_settings(20)
@example(num=128, method="sobol", percentiles=(50, 90, 100), chunk=50,
         shapers="two")
@given(num=st.one_of(st.integers(-1, 300), bad_scalars()),
       method=st.sampled_from(["sobol", "halton", "random", "x"]),
       percentiles=st.one_of(st.just((50, 90, 100)), bad_vectors()),
       chunk=st.one_of(st.just(20000), st.integers(-1, 100), bad_scalars()),
       shapers=st.sampled_from(["two", "one", "none", "string"]))
def test_monte_carlo(num, method, percentiles, chunk, shapers):
    sh = {"two": [ZV, SHAPERS["ZVD"]], "one": ZV, "none": [],
          "string": ["ZV"]}[shapers]
    out = call(cs.monte_carlo, PLANT, sh, num=num, method=method, seed=1,
               percentiles=percentiles, chunksize=chunk,
               names=("num", "method", "percentiles", "chunksize",
                      "shapers", "seed"))
    if not out.ok:
        return
    mc = out.value
    sl = sh if isinstance(sh, list) else [sh]
    assert mc.costs.shape == (len(sl), num)
    assert np.all(np.isfinite(mc.costs)) and np.all(mc.costs >= 0)
    for i, s in enumerate(sl):
        assert np.allclose(mc.costs[i], cs.residual_energy(PLANT, s,
                                                           mc.samples))
        for q in np.atleast_1d(percentiles):
            assert mc.percentile(q, s.name) == pytest.approx(
                np.percentile(mc.costs[i], q))


@fuzz_settings(20)
@given(kind=st.sampled_from(["energy", "vibration", "x"]),
       mode=st.one_of(st.integers(-1, 2), bad_scalars()),
       num=st.one_of(st.none(), st.integers(-1, 30), bad_scalars()),
       designs=st.sampled_from(["list", "one", "profile", "string", "empty"]))
def test_residual_response(kind, mode, num, designs):
    d = {"list": [ZV, SHAPERS["EI"]], "one": ZV,
         "profile": cs.BangBang([1.0, 2.0], 3.0), "string": "ZV",
         "empty": []}[designs]
    out = call(cs.residual_response, d, PLANT, kind=kind, mode=mode, num=num,
               names=("kind", "mode", "num", "design", "params"))
    if not out.ok:
        return
    r = out.value
    sl = d if isinstance(d, list) else [d]
    k = np.asarray(r.params, float).reshape(len(r.values[0]), -1)
    for s, v in zip(sl, r.values):
        s = s.to_shaper() if isinstance(s, cs.BangBang) else s
        expect = (cs.residual_energy(PLANT, s, k) if kind == "energy" else
                  cs.mode_residual_vibration(PLANT, s, k, mode=mode))
        assert np.allclose(v, expect, rtol=1e-9, atol=1e-12)


def square(x):
    return (x, x)


@fuzz_settings(20)
@given(items=st.one_of(st.lists(st.integers(-5, 5), max_size=6),
                       st.just("abc"), st.just(5), st.just(None)),
       chunksize=st.one_of(st.integers(-1, 4), bad_scalars()),
       executor=st.sampled_from([None, "pool", "string"]))
def test_map_chunks_and_design_sweep(items, chunksize, executor):
    with ThreadPoolExecutor(2) as pool:
        ex = {"pool": pool, None: None, "string": "executor"}[executor]
        names = ("items", "points", "chunksize", "executor", "function")
        out = call(cs.map_chunks, square, items, executor=ex,
                   chunksize=chunksize, names=names)
        if out.ok:
            assert list(out.value) == [square(x) for x in items]
        pts = None if not isinstance(items, list) else [
            1.0 + 0.1 * abs(x) for x in items]
        out = call(cs.design_sweep, cs.ZV, pts, executor=ex,
                   chunksize=chunksize, names=names)
        if out.ok:
            assert [s.allclose(cs.ZV(p)) for s, p in zip(out.value, pts)] \
                == [True] * len(pts)


# -- identification ------------------------------------------------------------
TWO_MODES = ct.tf([1.0], [1, 0.04, 1]) * ct.tf([16.0], [1, 0.4, 16.0])


@fuzz_settings(12)
@example(num_modes=None, zeta_max=0.2, confidence=0.95, kind=None,
         data="impulse")
@example(num_modes=2, zeta_max=0.2, confidence=0.9, kind=None, data="frd")
@given(num_modes=st.one_of(st.none(), st.integers(-1, 3), bad_scalars()),
       zeta_max=st.one_of(st.just(0.2), scalars(0.01, 0.9)),
       confidence=st.one_of(st.just(0.95), scalars(0.5, 0.99)),
       kind=st.sampled_from([None, "time", "frequency", "psd", "x"]),
       data=st.sampled_from(["impulse", "tuple", "frd", "garbage", "nan"]))
def test_estimate_modes(num_modes, zeta_max, confidence, kind, data):
    t = np.arange(0, 60, 0.05)
    resp = ct.impulse_response(TWO_MODES, t)
    y = np.asarray(resp.outputs).reshape(-1)
    d = {"impulse": resp, "tuple": (t, y), "frd": ct.frd(
        TWO_MODES, np.linspace(0.3, 8, 300)), "garbage": "data",
         "nan": (t, np.where(t > 30, np.nan, y))}[data]
    out = call(cs.estimate_modes, d, kind=kind, num_modes=num_modes,
               zeta_max=zeta_max, confidence=confidence,
               names=("data", "kind", "num_modes", "zeta_max", "confidence",
                      "timepts", "inputs"))
    if not out.ok:
        return
    assert data not in ("garbage", "nan")
    modes = list(out.value)
    wn = sorted(m.wn for m in modes)
    for m in modes:
        assert math.isfinite(m.wn) and 0 <= m.zeta < float(zeta_max)
        lo, hi = m.wn_interval
        assert lo <= m.wn <= hi
    if num_modes is None and zeta_max == 0.2:
        assert wn == pytest.approx([1.0, 4.0], rel=1e-3)


# -- from estimated modes to a shaper ------------------------------------------
class Estimate:
    """Stand-in for identify.ModeEstimate (the attributes used)."""

    def __init__(self, wn, zeta, wn_interval, zeta_interval):
        self.wn, self.zeta = wn, zeta
        self.wn_interval, self.zeta_interval = wn_interval, zeta_interval
        self.residue, self.amplitude, self.confidence = -0.5j, 1.0, 0.95


def modes_of(kind):
    good = [Estimate(2.0, 0.02, (1.8, 2.2), (0.015, 0.025)),
            Estimate(7.0, 0.05, (6.5, 7.5), (0.04, 0.06))]
    return {"good": good, "one": good[:1], "empty": [], "string": "modes",
            "bad interval": [Estimate(2.0, 0.02, (2.2, 1.8), (0.0, 0.1))],
            "nan": [Estimate(math.nan, 0.02, (1.8, 2.2), (0.0, 0.1))],
            "unstable": [Estimate(2.0, -0.1, (1.8, 2.2), (-0.2, 0.0))]}[kind]


MODE_KINDS = ["good", "one", "empty", "string", "bad interval", "nan",
              "unstable"]


@fuzz_settings(20)
@example(kind="good", vtol=None, widen=1.0)
@given(kind=st.sampled_from(MODE_KINDS),
       vtol=st.one_of(st.none(), scalars(0.02, 0.2)),
       widen=st.one_of(st.just(1.0), scalars(0.5, 2)))
def test_si_from_modes(kind, vtol, widen):
    modes = modes_of(kind)
    out = call(cs.si_from_modes, modes, vtol=vtol, widen=widen,
               names=("modes", "vtol", "widen", "wn", "zeta", "interval"))
    if not out.ok:
        return
    assert kind in ("good", "one")
    s = out.value.shaper
    v = 0.05 if vtol is None else float(vtol)
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-9)
    for m in modes:
        lo, hi = m.wn_interval
        mid = 0.5 * (lo + hi)
        lo, hi = mid - float(widen) * (mid - lo), mid + float(widen) * (hi - mid)
        for w in np.linspace(lo, hi, 41):
            assert vibration(s.amplitudes, s.times, w, m.zeta) <= v * (1 + 1e-4)


@fuzz_settings(20)
@example(kind="good", widen=1.0, participation=None)
@given(kind=st.sampled_from(MODE_KINDS),
       widen=st.one_of(st.just(1.0), scalars(0.5, 2)),
       participation=st.one_of(st.none(), st.just([1.0, 0.5]), bad_vectors(2)))
def test_uncertain_plant_from_modes(kind, widen, participation):
    if kind == "one" and participation is not None:
        participation = participation[:1] if isinstance(participation,
                                                        list) else participation
    out = call(cs.uncertain_plant_from_modes, modes_of(kind), widen=widen,
               participation=participation,
               names=("modes", "widen", "participation", "wn", "zeta",
                      "interval"))
    if not out.ok:
        return
    assert kind in ("good", "one")
    plant = out.value
    F = cs.residual_energy(plant, ZV, plant.grid(5))
    assert np.all(np.isfinite(F)) and np.all(F >= 0)


@fuzz_settings(10)
@example(kind="good", candidates="list", vtol=None, num=201)
@example(kind="one", candidates=None, vtol=0.1, num=201)
@given(kind=st.sampled_from(["good", "one", "empty", "string", "nan"]),
       candidates=st.sampled_from([None, "list", "string"]),
       vtol=st.one_of(st.none(), scalars(0.02, 0.2)),
       num=st.one_of(st.just(201), st.integers(-1, 50), bad_scalars()))
def test_compare_shapers(kind, candidates, vtol, num):
    cand = {None: None, "list": {"ZV": cs.ZV(2.0, 0.02),
                                 "ZVD": cs.ZVD(2.0, 0.02)},
            "string": "ZV"}[candidates]
    out = call(cs.compare_shapers, modes_of(kind), cand, vtol=vtol,
               num=num, minimax_options={"grid": 5, "maxiter": 20},
               names=("modes", "candidates", "vtol", "num", "modes_or_plant",
                      "minimax_options"))
    if not out.ok:
        return
    assert kind in ("good", "one")
    result = out.value
    v = 0.05 if vtol is None else float(vtol)
    for row in result.rows:
        s = row.shaper
        worst = max(vibration(s.amplitudes, s.times, w, m.zeta)
                    for m in modes_of(kind)
                    for w in np.linspace(*m.wn_interval, 201))
        assert row.worst_vibration >= worst * (1 - 1e-3) - 1e-9
        assert row.meets_vtol == (row.worst_vibration <= v * (1 + 1e-6))
