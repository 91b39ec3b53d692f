"""Fuzz of the designers, the bang-bang profile and the config defaults.

Laws checked here: a design's impulses sum to its DC gain and are sorted;
a successful minimax design's ``max_cost`` bounds the residual energy on a
dense grid computed here; ``worst_case`` is at least the maximum of the
cost on a grid; a bang-bang profile's samples are its levels and its
shaper is the sum of its steps; a bad ``shapers.*`` default is refused by
the call that uses it, with a message naming the default.
"""

import math
import numbers

import control as ct
import numpy as np
import pytest
from fuzzlib import (
    bad_scalars,
    bad_vectors,
    call,
    frd_closed_form,
    fuzz_settings,
    scalars,
)
from hypothesis import example, given
from hypothesis import strategies as st

import control_shapers as cs

DENSE = np.linspace(0.7, 1.3, 1201)


def real(v):
    return (isinstance(v, (int, float, np.integer, np.floating))
            and not isinstance(v, (bool, np.bool_)) and math.isfinite(v))


def spring(k):
    return cs.MechanicalSystem(np.ones_like(k), 0.2 * np.ones_like(k), k, k)


def oscillator(k):
    """Floating oscillator of Eq. 44 (vectorized), energy of Eq. 16."""
    k = np.asarray(k, float)
    K = np.stack([np.stack([k, -k], -1), np.stack([-k, k], -1)], -2)
    return cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), K, [1, 0],
                               target=[1, 1], virtual_spring=[1, 0])


PLANT = cs.UncertainPlant(spring, {"k": (0.7, 1.3)}, nominal={"k": 1.0},
                          vectorized=True)
FLOATING = cs.UncertainPlant(oscillator, {"k": (0.7, 1.3)},
                             nominal={"k": 1.0}, vectorized=True)


@pytest.fixture(autouse=True)
def _coarse_check():
    ct.set_defaults("shapers", check_grid=201)


DESIGN_NAMES = ("plant", "initial", "num_impulses", "grid", "max_duration",
                "weighting", "engine", "refine", "tol", "maxiter",
                "max_refinements", "method", "positive", "zero_at_nominal")


@fuzz_settings(15)
@example(num_impulses=None, grid=9, tol=1e-8, maxiter=30, max_duration=None,
         initial=None, weighting=None)
@example(num_impulses=4, grid=7, tol=1e-8, maxiter=40, max_duration=8.0,
         initial="ZVD", weighting="uniform")
@given(num_impulses=st.one_of(st.none(), st.integers(-1, 5), bad_scalars()),
       grid=st.one_of(st.none(), st.integers(-1, 9), bad_scalars()),
       tol=st.one_of(st.just(1e-8), scalars(1e-10, 1e-4)),
       maxiter=st.one_of(st.integers(-1, 60), bad_scalars()),
       max_duration=st.one_of(st.none(), scalars(4, 10)),
       initial=st.sampled_from([None, "ZVD", "string", "ZV fast"]),
       weighting=st.sampled_from([None, "uniform", "gaussian", "x"]))
def test_minimax_design(num_impulses, grid, tol, maxiter, max_duration,
                        initial, weighting):
    init = {None: None, "ZVD": cs.ZVD(1.0, 0.1), "string": "ZVD",
            "ZV fast": cs.ZV(50.0)}[initial]
    if isinstance(grid, int) and grid > 9:
        grid = 9
    out = call(cs.minimax_design, PLANT, init, num_impulses=num_impulses,
               grid=grid, tol=tol, maxiter=maxiter, max_duration=max_duration,
               weighting=weighting, names=DESIGN_NAMES)
    if not out.ok:
        return
    result = out.value
    shaper = result.shaper
    assert np.all(np.isfinite(shaper.amplitudes))
    assert shaper.times[0] == 0 and np.all(np.diff(shaper.times) > 0)
    assert shaper.amplitudes.sum() == pytest.approx(1.0, abs=1e-8)
    assert math.isfinite(result.max_cost) and result.max_cost >= 0
    if max_duration is not None:
        assert shaper.duration <= float(max_duration) * (1 + 1e-6)
    if result.success:
        F = cs.residual_energy(PLANT, shaper, DENSE)
        assert F.max() <= result.max_cost * (1 + 1e-5) + 1e-12


@pytest.mark.parametrize("designer", ["minimax", "bangbang"])
@pytest.mark.parametrize("tol", [-1.0, 0.0, math.nan])
def test_designer_bad_tol(designer, tol):
    if designer == "minimax":
        out = call(cs.minimax_design, PLANT, grid=9, tol=tol, names=("tol",))
    else:
        out = call(cs.bangbang_design, FLOATING, 3, grid=9, tol=tol,
                   names=("tol",))
    assert not out.ok


@fuzz_settings(25)
@example(kind="ok", num=None)
@example(kind="negative", num=101)
@given(kind=st.sampled_from(["ok", "nan", "inf", "negative", "shape",
                             "string", "raises"]),
       num=st.one_of(st.none(), st.integers(-1, 301), bad_scalars()))
def test_worst_case(kind, num):

    def cost(p):
        k = np.asarray(p, float)[:, 0]
        value = (k - 0.9) ** 2
        if kind == "nan":
            value = np.where(k > 1.2, np.nan, value)
        elif kind == "inf":
            value = np.where(k > 1.2, np.inf, value)
        elif kind == "negative":
            value = -value
        elif kind == "shape":
            value = value[:-1]
        elif kind == "string":
            return "cost"
        elif kind == "raises":
            raise ValueError("cost: refused by the test")
        return value

    if isinstance(num, int) and num > 301:
        num = 301
    out = call(cs.worst_case, PLANT, cost, num=num,
               names=("cost", "num", "plant"))
    if not out.ok:
        return
    assert kind in ("ok", "negative")
    value, where = out.value
    assert math.isfinite(value)
    grid = np.linspace(0.7, 1.3, 601)[:, None]
    assert value >= cost(grid).max() - 1e-12
    assert value == pytest.approx(float(cost(np.atleast_2d(where))[0]))


@pytest.mark.parametrize("bad", [np.nan, np.inf, "string"])
def test_worst_case_bad_cost(bad):
    def cost(p):
        k = np.asarray(p, float)[:, 0]
        if bad == "string":
            return "cost"
        return np.where(k > 1.2, bad, (k - 0.9) ** 2)
    out = call(cs.worst_case, PLANT, cost, names=("cost",))
    assert not out.ok


@pytest.mark.parametrize("num", [1, math.nan, 1.5])
def test_worst_case_bad_num(num):
    # num=1 reports the nominal 0.01 as the worst case of a cost whose
    # maximum over the box is 0.16.
    out = call(cs.worst_case, PLANT, lambda p: (np.asarray(p)[:, 0] - .9) ** 2,
               num=num, names=("num",))
    assert not out.ok or out.value[0] == pytest.approx(0.16)


@fuzz_settings(20)
@given(design=st.sampled_from(["ZV", "ZVD", "profile", "result", "string",
                               "none"]),
       plant=st.sampled_from(["uncertain", "mechanical", "tf", "string"]))
def test_worst_residual(design, plant):
    d = {"ZV": cs.ZV(1.0, 0.1), "ZVD": cs.ZVD(1.0, 0.1),
         "profile": cs.BangBang([1.0, 2.0], 3.0), "string": "ZV",
         "none": None,
         "result": cs.minimax_design(PLANT, grid=9, maxiter=30)}[design]
    p = {"uncertain": PLANT, "mechanical": cs.MechanicalSystem(1, .2, 1, 1),
         "tf": ct.tf([1], [1, 0.2, 1]), "string": "plant"}[plant]
    out = call(cs.worst_residual, p, d, names=("plant", "design"))
    if not out.ok:
        return
    assert plant != "string" and design not in ("string", "none")
    value, where = out.value
    shaper = (d.shaper if design == "result" else
              d.to_shaper() if design == "profile" else d)
    if plant != "uncertain":
        # A fixed plant: its one residual energy, at no parameters.
        assert where.size == 0
        assert value == pytest.approx(float(cs.residual_energy(p, shaper)),
                                      rel=1e-12, abs=1e-300)
        return
    F = cs.residual_energy(PLANT, shaper, DENSE)
    assert value >= F.max() * (1 - 1e-9)
    assert value == pytest.approx(
        float(cs.residual_energy(PLANT, shaper, np.atleast_1d(where))[0]),
        rel=1e-9)


@pytest.mark.parametrize("plant", [cs.MechanicalSystem(1, .2, 1, 1),
                                   ct.tf([1], [1, 0.2, 1]), "plant"])
def test_worst_residual_fixed_plant(plant):
    call(cs.worst_residual, plant, cs.ZV(1.0, 0.1), names=("plant",))


# -- bang-bang ---------------------------------------------------------------
@fuzz_settings(40)
@given(switch=st.one_of(st.lists(st.floats(0, 5), max_size=4), bad_vectors()),
       t_final=scalars(0.5, 6), u_max=st.one_of(st.just(1.0), scalars(0.1, 3)),
       levels=st.one_of(st.none(), bad_vectors()),
       timepts=st.one_of(st.just("grid"), bad_vectors()))
def test_bangbang_profile(switch, t_final, u_max, levels, timepts):
    out = call(cs.BangBang, switch, t_final, u_max=u_max, levels=levels,
               names=("switch_times", "t_final", "u_max", "levels", "name"))
    if not out.ok:
        return
    bb = out.value
    s = np.asarray(switch, float).reshape(-1)
    tf = float(t_final)
    assert np.all(np.diff(s) >= 0) and np.all(s >= 0) and np.all(s <= tf)
    lv = (float(u_max) * (-1.0) ** np.arange(s.size + 1) if levels is None
          else np.asarray(levels, float))
    assert np.all(np.abs(lv) <= float(u_max) * (1 + 1e-12))
    edges = np.r_[0.0, s, tf]
    if isinstance(timepts, str) and timepts == "grid":
        timepts = np.linspace(-0.5, tf + 0.5, 37)
    u = call(bb.sample, timepts, names=("timepts",))
    if u.ok:
        t = np.asarray(timepts, float)
        j = np.searchsorted(edges, t, side="right") - 1
        expect = np.where((t >= 0) & (t < tf),
                          lv[np.clip(j, 0, lv.size - 1)], 0.0)
        # Exactly at a switch the level may be either side's.
        at_edge = np.isclose(t[..., None], edges).any(-1)
        assert np.all((u.value == expect) | at_edge)
    shaper = bb.to_shaper()
    # The shaper's steps are the level changes at the edges: same H(j w).
    steps = np.diff(np.r_[0.0, lv, 0.0])
    assert shaper.amplitudes.sum() == pytest.approx(0.0, abs=1e-12)
    omega = np.array([0.3, 1.0, 2.0]) / max(1.0, tf)
    assert np.allclose(frd_closed_form(shaper.amplitudes, shaper.times, omega),
                       frd_closed_form(steps, edges, omega), atol=1e-9)
    assert not any(isinstance(v, (bool, np.bool_, str))
                   for v in np.ravel(np.asarray(switch, dtype=object)))


@pytest.mark.parametrize("timepts", [[math.nan], [0.5, math.nan], ["a"],
                                     [True], [[1.0], [1.0, 2.0]], [1j]])
def test_bangbang_sample_refuses(timepts):
    for switch in (["1.0"], [True], [[1.0], [1.0, 2.0]]):
        assert not call(cs.BangBang, switch, 3.0,
                        names=("switch_times",)).ok
    assert not call(cs.BangBang, [1.0], 3.0, levels=["1", "-1"],
                    names=("levels",)).ok
    # BangBang.sample([nan]) returned a level.
    out = call(cs.BangBang([1.0, 2.0], 3.0).sample, timepts,
               names=("timepts",))
    assert not out.ok


@fuzz_settings(10)
@example(num=3, objective="minimax", target=None, u_max=1.0)
@example(num=3, objective="time", target=[1.0, 1.0], u_max=1.0)
@given(num=st.one_of(st.integers(-1, 5), bad_scalars()),
       objective=st.sampled_from(["minimax", "time", "x", None]),
       target=st.one_of(st.none(), st.just([1.0, 1.0]), bad_vectors(2)),
       u_max=st.one_of(st.just(1.0), scalars(0.5, 2)))
def test_bangbang_design(num, objective, target, u_max):
    out = call(cs.bangbang_design, FLOATING, num, objective=objective,
               target=target, u_max=u_max, grid=9, maxiter=40,
               names=("num_switches", "objective", "target", "u_max", "grid",
                      "plant"))
    if not out.ok:
        return
    r = out.value
    p = r.profile
    s = np.asarray(p.switch_times)
    assert np.all(np.diff(s) >= 0) and s.size == num
    assert 0 < p.t_final and np.all(s <= p.t_final)
    assert np.all(np.abs(p.levels) <= float(u_max) * (1 + 1e-9))
    assert math.isfinite(r.max_cost) and r.max_cost >= 0
    if r.success and objective == "minimax":
        F = cs.residual_energy(FLOATING, p.to_shaper(), DENSE)
        assert F.max() <= r.max_cost * (1 + 1e-5) + 1e-12


@pytest.mark.parametrize("target", [["a", "b"], [1 + 1j, 1.0],
                                    [[1.0], [1.0, 2]]])
def test_bangbang_target_types(target):
    call(cs.bangbang_design, FLOATING, 3, target=target, grid=9, maxiter=40,
         names=("target",))


@fuzz_settings(25)
@example(num=3, antisymmetric=True, u_max=1.0, x=[1.0, 2.0])
@given(num=st.one_of(st.integers(-1, 7), bad_scalars()),
       antisymmetric=st.sampled_from([True, False, "yes", None]),
       u_max=scalars(0.5, 2), x=bad_vectors(4))
def test_bangbang_parameterization(num, antisymmetric, u_max, x):
    out = call(cs.bangbang_parameterization, num,
               antisymmetric=antisymmetric, u_max=u_max,
               names=("num_switches", "antisymmetric", "u_max"))
    if not out.ok:
        return
    param = out.value
    steps = call(param.steps, x, names=("x",))
    if steps.ok:
        amplitudes, times = steps.value
        assert np.all(np.isfinite(amplitudes)) and np.all(np.isfinite(times))
        assert amplitudes.sum() == pytest.approx(0.0, abs=1e-9)


# -- config defaults -------------------------------------------------------------
DEFAULT_USERS = {
    "vtol": lambda: cs.EI(1.0),
    "grid": lambda: PLANT.grid(),
    "duration_factor": lambda: cs.minimax_design(PLANT, grid=9, maxiter=20),
    "check_grid": lambda: cs.worst_case(
        PLANT, lambda p: (np.asarray(p)[:, 0] - 0.9) ** 2),
    "samples_per_period": lambda: cs.shaped_response(
        ct.tf([1], [1, 0.2, 1]), cs.ZV(1.0, 0.1)),
}


@fuzz_settings(40)
@given(key=st.sampled_from(sorted(DEFAULT_USERS)),
       value=st.one_of(bad_scalars(), st.integers(-2, 3),
                       st.floats(-1, 2)))
def test_config_defaults(key, value):
    # The fixture resets once per test, not per example.
    cs.reset_defaults()
    ct.set_defaults("shapers", check_grid=201)
    ct.set_defaults("shapers", **{key: value})
    out = call(DEFAULT_USERS[key], names=(key, "num"))
    if not out.ok:
        return
    integer = isinstance(value, numbers.Integral) and not isinstance(
        value, (bool, np.bool_))
    ok = {
        "vtol": real(value) and 0 < value < 1,
        "grid": integer and value >= 1,
        "duration_factor": real(value) and value > 0,
        "check_grid": integer and value >= 3,
        "samples_per_period": integer and value >= 2,
    }[key]
    assert ok, f"shapers.{key}={value!r} was used"
    if key == "check_grid":
        value_, where = out.value
        assert value_ == pytest.approx(0.16, abs=1e-9)  # at k = 1.3


def test_config_check_grid_refused():
    # check_grid=1 reported a worst case of 8.7e-17.
    ct.set_defaults("shapers", check_grid=1)
    with pytest.raises(ValueError, match="shapers.check_grid"):
        cs.worst_case(PLANT, lambda p: (np.asarray(p)[:, 0] - 0.9) ** 2)
    ct.set_defaults("shapers", samples_per_period=0)
    with pytest.raises(ValueError, match="shapers.samples_per_period"):
        cs.shaped_response(ct.tf([1], [1, 0.2, 1]), cs.ZV(1.0, 0.1))
