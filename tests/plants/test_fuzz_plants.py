"""Fuzz of the plants and the residual engine.

Laws checked independently: ``to_ss`` is ``[[0, 1], [-k/m, -c/m]]``; the
terminal state is one Van Loan exponential per step (tests/reference.py);
``F = sqrt(1/2 e^T Q e)`` with ``Q = diag(k, m)``; the default weight of a
transfer function gives ``F**2 = 1/2 int (1 - y)**2 dt``, which for
``w**2 / (s**2 + 2 zeta w s + w**2)`` is ``(1 + 4 zeta**2) / (8 zeta w)``;
grid and samples stay in the box; Gaussian weights follow Eq. 17.
"""

import math

import control as ct
import numpy as np
import pytest
from fuzzlib import (
    any_kind,
    bad_scalars,
    bad_vectors,
    call,
    fuzz_settings,
    scalars,
    vibration,
)
from hypothesis import example, given
from hypothesis import strategies as st
from reference import expm_state

import control_shapers as cs

PLANT_NAMES = ("M", "C", "K", "D", "target", "virtual_spring", "name", "m",
               "mass", "stiffness", "damping")


def real(v):
    return (isinstance(v, (int, float, np.floating, np.integer))
            and not isinstance(v, (bool, np.bool_)) and math.isfinite(v))


# -- MechanicalSystem --------------------------------------------------------
@fuzz_settings(40)
@given(m=scalars(0.1, 10), c=scalars(0, 2), k=scalars(0.1, 10),
       d=scalars(0.1, 10))
def test_mechanical_system(m, c, k, d):
    out = call(cs.MechanicalSystem, m, c, k, d, names=PLANT_NAMES)
    if not out.ok:
        return
    if any(np.size(v) > 1 or np.ndim(v) > 1 for v in (m, c, k, d)):
        return  # a documented stack of 1-DOF systems
    m, c, k, d = (np.asarray(v).item() for v in (m, c, k, d))
    assert all(map(real, (m, c, k, d))), "a non-real matrix was accepted"
    m, c, k, d = map(float, (m, c, k, d))
    assert m > 0 and k >= 0, f"M={m}, K={k} accepted"
    sys = out.value.to_ss()
    assert np.allclose(sys.A, [[0, 1], [-k / m, -c / m]], rtol=1e-12)
    assert np.allclose(np.ravel(sys.B), [0, d / m], rtol=1e-12)
    Q = out.value.energy_weight()
    assert np.allclose(Q, np.diag([k, m]), rtol=1e-12)
    # The reference (one expm per step) is itself inexact for w t >> 1e3.
    if 0 < k / m <= 1e6 and abs(c / m) <= 1e3 and abs(d / m) <= 1e100 and (
            1e-100 < m < 1e100):
        zv = cs.ZV(1.0, 0.1)
        x = cs.terminal_state(out.value, zv)
        ref = expm_state(np.asarray(sys.A), np.ravel(sys.B), zv.amplitudes,
                         zv.times, zv.times[-1])
        assert np.allclose(x, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
        e = ref - np.array([d / k, 0.0])
        F = cs.residual_energy(out.value, zv)
        assert F == pytest.approx(math.sqrt(0.5 * e @ np.diag([k, m]) @ e),
                                  rel=1e-6, abs=1e-12 * math.sqrt(m + k))


@pytest.mark.parametrize("args", [
    (1 + 1j, 0.1, 1.0, 1.0), (np.array([[1 + 0j]]), 0.1, 1.0, 1.0),
    ("1", 0.1, 1.0, 1.0), (1.0, 0.1, 1.0, "abc"), (1.0, 0.0, 1.0, 1 + 0j),
    (np.eye(2), np.zeros((2, 2)), np.eye(2), ["a", "b"])])
def test_mechanical_array_types(args):
    out = call(cs.MechanicalSystem, *args, names=("M", "C", "K", "D"))
    assert not out.ok


@pytest.mark.parametrize("empty", ["M", "C", "K", "D"])
def test_mechanical_empty_arrays(empty):
    # An empty array is no system (it was a stack of none, or a numpy
    # reshape error that named no argument).
    args = {"M": 1.0, "C": 0.0, "K": 1.0, "D": 1.0, empty: []}
    with pytest.raises(ValueError, match=f"{empty} must not be empty"):
        cs.MechanicalSystem(**args)


@fuzz_settings(25)
@example(M=np.eye(2), K="ok", D=[1.0, 0.0], target=None, spring=None)
@example(M=np.eye(2), K="singular", D=[1.0, 0.0], target=[1.0, 1.0],
         spring=[1.0, 0.0])
@given(M=st.one_of(bad_vectors(2), st.just(np.eye(2)), st.just(np.eye(3)),
                   st.just(-np.eye(2)), st.just([[1.0, 2.0], [0.0, 1.0]])),
       K=st.sampled_from(["ok", "singular", "nonsym", "nan", "shape"]),
       D=st.one_of(st.just([1.0, 0.0]), bad_vectors(2)),
       target=st.one_of(st.none(), st.just([1.0, 1.0]), bad_vectors(2)),
       spring=st.one_of(st.none(), st.just([1.0, 0.0]), bad_vectors(2)))
def test_mechanical_two_dof(M, K, D, target, spring):
    Kmat = {"ok": [[2.0, -1.0], [-1.0, 2.0]], "singular": [[1., -1.], [-1., 1.]],
            "nonsym": [[2.0, -1.0], [0.0, 2.0]],
            "nan": [[np.nan, 0.0], [0.0, 1.0]], "shape": np.eye(3)}[K]
    out = call(cs.MechanicalSystem, M, np.zeros((2, 2)), Kmat, D,
               target=target, virtual_spring=spring, names=PLANT_NAMES)
    if not out.ok:
        return
    plant = out.value
    Mm = np.asarray(M, float)
    assert Mm.shape == (2, 2) and np.allclose(Mm, Mm.T)
    assert np.all(np.linalg.eigvalsh(Mm) > 0)
    assert K in ("ok", "singular")
    ss = call(plant.to_ss, names=PLANT_NAMES + ("stack",))
    if not ss.ok:
        return
    sys = ss.value
    Ainv = -np.linalg.solve(Mm, np.asarray(Kmat))
    assert np.allclose(np.asarray(sys.A)[2:, :2], Ainv)
    zv = cs.ZV(1.0)
    res = call(cs.residual_energy, plant, zv, names=PLANT_NAMES)
    if res.ok:
        assert np.isfinite(res.value) and res.value >= 0


# -- transfer-function plants: the default weight -----------------------------
def ise_energy(w, zeta):
    """F of a unit step into w^2/(s^2 + 2 zeta w s + w^2), closed form."""
    return math.sqrt((1 + 4 * zeta ** 2) / (8 * zeta * w))


@fuzz_settings(30)
@given(logw=st.floats(-6, 6), zeta=st.floats(0.01, 0.9))
def test_default_weight_closed_form(logw, zeta):
    w = 10.0 ** logw
    sys = ct.tf([w * w], [1, 2 * zeta * w, w * w])
    out = call(cs.residual_energy, sys, cs.Shaper([1.0], [0.0]), Q="output",
               names=("plant", "sys", "Q"))
    assert out.ok, out.error
    assert out.value == pytest.approx(ise_energy(w, zeta), rel=1e-6)


@pytest.mark.parametrize("w", [1e6, 1e-6, 3e5, 3e-6])
def test_output_weight_extreme_frequencies(w):
    # 0.0 instead of 0.00114 at 1e6 rad/s.
    sys = ct.tf([w * w], [1, 0.2 * w, w * w])
    out = call(cs.residual_energy, sys, cs.Shaper([1.0], [0.0]), Q="output",
               names=("plant",))
    assert out.ok and out.value == pytest.approx(ise_energy(w, 0.1), rel=1e-6)


PLANTS = {
    "static": lambda: ct.tf([2.0], [1.0]),
    "unstable": lambda: ct.tf([1.0], [1, -0.2, 1]),
    "undamped": lambda: ct.tf([1.0], [1, 0, 1]),
    "integrator": lambda: ct.tf([1.0], [1, 0.1, 0]),
    "discrete": lambda: ct.sample_system(ct.tf([1.0], [1, 0.2, 1]), 0.1),
    "mimo": lambda: ct.ss(-np.eye(2), np.eye(2), np.eye(2), 0),
    "mimo tf": lambda: ct.tf([[[1], [1]]], [[[1, 0.1, 1], [1, 0.2, 4]]]),
    "string": lambda: "plant",
    "none": lambda: None,
    "ok": lambda: ct.tf([1.0], [1, 0.2, 1]),
}


@fuzz_settings(40)
@example(kind="ok", Q=None, t_final=None, func="energy")
@example(kind="ok", Q=np.eye(2), t_final=5.0, func="gradient")
@example(kind="ok", Q=None, t_final=5.0, func="state")
@example(kind="ok", Q=None, t_final=None, func="vibration")
@given(kind=st.sampled_from(sorted(PLANTS)),
       Q=st.one_of(st.none(), st.just(np.eye(2)), st.just(-np.eye(2)),
                   st.just(np.eye(3)), bad_vectors(2)),
       t_final=st.one_of(st.none(), scalars(0, 20)),
       func=st.sampled_from(["energy", "gradient", "state", "vibration"]))
def test_residual_functions_on_plants(kind, Q, t_final, func):
    plant = PLANTS[kind]()
    zv = cs.ZV(1.0, 0.1)
    names = ("plant", "sys", "Q", "t_final", "shaper", "target", "mode",
             "params")
    if func == "energy":
        out = call(cs.residual_energy, plant, zv, t_final=t_final, Q=Q,
                   names=names)
    elif func == "gradient":
        out = call(cs.residual_energy_gradient, plant, zv, t_final=t_final,
                   Q=Q, names=names)
    elif func == "state":
        out = call(cs.terminal_state, plant, zv, t_final=t_final, names=names)
    else:
        out = call(cs.mode_residual_vibration, plant, zv, names=names)
    if not out.ok:
        return
    # A sampled plant is read as its continuous-time equivalent.
    assert kind in ("ok", "undamped", "integrator", "unstable",
                    "discrete"), f"{kind} plant accepted by {func}"
    values = out.value if isinstance(out.value, tuple) else (out.value,)
    for v in values:
        assert np.all(np.isfinite(np.asarray(v, dtype=complex)))
    if func == "energy":
        assert np.all(np.asarray(out.value) >= 0)
    if func == "state" and t_final is not None:
        assert t_final >= zv.times[-1]
    if func == "vibration":
        w, z, _ = ct.damp(plant, doprint=False)
        assert out.value == pytest.approx(
            vibration(zv.amplitudes, zv.times, w[0], z[0]), rel=1e-9,
            abs=1e-12)


# -- the engine ---------------------------------------------------------------
ENGINE_PLANT = cs.MechanicalSystem(1.0, 0.2, 1.5, 1.5)
A_REF = np.array([[0.0, 1.0], [-1.5, -0.2]])
B_REF = np.array([0.0, 1.5])


@fuzz_settings(40)
@given(amplitudes=st.one_of(st.lists(st.floats(-2, 2), min_size=1,
                                     max_size=4), bad_vectors()),
       times=st.one_of(st.lists(st.floats(0, 8), min_size=1, max_size=4),
                       bad_vectors()),
       t_final=st.one_of(st.none(), scalars(0, 20)),
       gradient=st.booleans())
def test_engine(amplitudes, times, t_final, gradient):
    engine = cs.ResidualEngine(ENGINE_PLANT)
    out = call(engine.energy_squared, amplitudes, times, t_final,
               gradient=gradient,
               names=("amplitudes", "times", "t_final", "gradient"))
    if not out.ok:
        return
    # A scalar with one time is one step: accepted as a 1-vector.
    a = np.atleast_1d(np.asarray(amplitudes, float))
    t = np.atleast_1d(np.asarray(times, float))
    assert a.shape == t.shape and a.ndim == 1 and a.size >= 1
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(t)) and np.all(t >= 0)
    tf = float(t_final) if t_final is not None else float(t.max())
    assert tf >= t.max()
    e = expm_state(A_REF, B_REF, a, t, tf) - np.array([a.sum(), 0.0])
    J_ref = 0.5 * e @ np.diag([1.5, 1.0]) @ e
    J = out.value[0] if gradient else out.value
    assert J.shape == (1,)
    assert J[0] == pytest.approx(J_ref, rel=1e-8, abs=1e-12)
    if gradient:
        h = 1e-6
        for i in range(a.size):
            da = np.zeros_like(a)
            da[i] = h
            fd = (engine.energy_squared(a + da, t, tf)
                  - engine.energy_squared(a - da, t, tf)) / (2 * h)
            assert out.value[1][0, i] == pytest.approx(fd[0], rel=1e-4,
                                                       abs=1e-6)


@pytest.mark.parametrize("amplitudes, times, t_final", [
    ([0.5, 0.5], [2.0, 0.0], None), ([0.5, 0.5], [0.0, -1.0], None),
    ([0.5, 0.5], [0.0, math.nan], None), ([math.nan, 0.5], [0.0, 1.0], None),
    ([0.5, 0.5], [0.0, 1.0], math.nan), ([0.5, 0.5], [0.0, 1.0], math.inf),
    ([0.5, 0.5], [0.0, 1.0], "5")])
def test_engine_bad_times(amplitudes, times, t_final):
    engine = cs.ResidualEngine(ENGINE_PLANT)
    out = call(engine.energy_squared, amplitudes, times, t_final,
               names=("amplitudes", "times", "t_final"))
    if out.ok:
        t = np.sort(np.asarray(times, float))
        order = np.argsort(np.asarray(times, float))
        a = np.asarray(amplitudes, float)[order]
        e = expm_state(A_REF, B_REF, a, t, t[-1]) - [a.sum(), 0]
        assert out.value[0] == pytest.approx(0.5 * e @ np.diag([1.5, 1]) @ e)


def test_engine_ragged_times():
    engine = cs.ResidualEngine(ENGINE_PLANT)
    call(engine.energy_squared, [0.5, 0.5], [[1.0], [2.0, 3.0]],
         names=("amplitudes", "times"))


@fuzz_settings(8)
@given(rtol=scalars(1e-10, 1e-6), atol=scalars(1e-12, 1e-8))
def test_integration_engine(rtol, atol):
    # rtol=nan makes solve_ivp loop for ever: only valid tolerances until
    # the constructor checks them (test_integration_tolerances).
    out = call(cs.IntegrationEngine, ENGINE_PLANT, rtol=rtol, atol=atol,
               names=("rtol", "atol"))
    if not out.ok:
        return
    assert real(rtol) and rtol > 0 and real(atol) and atol >= 0
    zv = cs.ZV(1.0, 0.1)
    x = out.value.state(zv.amplitudes, zv.times)
    ref = expm_state(A_REF, B_REF, zv.amplitudes, zv.times, zv.times[-1])
    assert np.allclose(x[0], ref, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("rtol, atol", [(math.nan, 1e-12), (1e-10, math.nan),
                                        (1e300, 1e-12), (math.inf, 1e-12),
                                        (1e-10, 0.0), (1e-10, 5e-324),
                                        (-1.0, 1e-12), ("1e-6", 1e-12)])
def test_integration_tolerances(rtol, atol):
    # Only the constructor: with rtol=nan, state() never returns.
    out = call(cs.IntegrationEngine, ENGINE_PLANT, rtol=rtol, atol=atol,
               names=("rtol", "atol"))
    assert not out.ok


# -- UncertainPlant -------------------------------------------------------------
def build_k(k):
    return cs.MechanicalSystem(1.0, 0.2, k, k)


def build_vec(k):
    return cs.MechanicalSystem(np.ones_like(k), 0.2 * np.ones_like(k), k, k)


BUILDS = {
    "ok": build_k,
    "nan": lambda k: cs.MechanicalSystem(1.0, 0.2, k * np.nan, k),
    "string": lambda k: "plant",
    "raises": lambda k: 1 / 0,
    "tf": lambda k: ct.tf([k], [1, 0.2, k]),
    "not callable": 5,
}


@fuzz_settings(40)
@example(build="ok", low=0.7, high=1.3, nominal=1.0, bounds_kind="dict")
@example(build="tf", low=0.7, high=1.3, nominal=None, bounds_kind="dict")
@given(build=st.sampled_from(sorted(BUILDS)),
       low=scalars(0.5, 0.9), high=scalars(1.1, 1.5),
       nominal=st.one_of(st.none(), scalars(0.9, 1.1)),
       bounds_kind=st.sampled_from(["dict", "list", "empty", "none",
                                    "extra"]))
def test_uncertain_plant(build, low, high, nominal, bounds_kind):
    b = BUILDS[build]
    bounds = {"dict": {"k": (low, high)}, "list": [(low, high)], "empty": {},
              "none": None, "extra": {"k": (low, high), "m": (1, 2)}}[
                  bounds_kind]
    nom = None if nominal is None else {"k": nominal}
    names = ("build", "bounds", "nominal", "k", "lower", "upper", "params",
             "M", "C", "K", "D", "plant")
    out = call(cs.UncertainPlant, b, bounds, nom, names=names)
    if not out.ok:
        return
    plant = out.value
    assert bounds_kind == "dict" and callable(b)
    assert real(low) and real(high) and low < high
    lo, hi = float(low), float(high)
    g = call(plant.grid, 5, names=("num", "build", "plant", "params"))
    if g.ok:
        assert g.value.shape == (5, 1)
        assert np.allclose(g.value[:, 0], np.linspace(lo, hi, 5))
    F = call(cs.residual_energy, plant, cs.ZV(1.0, 0.1), [lo, hi],
             names=names)
    if F.ok:
        assert build in ("ok", "tf"), f"build {build} gave {F.value}"
        assert np.all(np.isfinite(F.value)) and np.all(F.value >= 0)


@fuzz_settings(40)
@given(num=st.one_of(st.integers(-2, 12), bad_scalars(),
                     st.lists(st.integers(0, 5), max_size=3)),
       n=st.one_of(st.integers(-2, 50), bad_scalars()),
       method=st.sampled_from(["sobol", "halton", "random", "gaussian",
                               "x", None]),
       seed=st.one_of(st.none(), st.integers(0, 5), st.just("x")),
       params=any_kind())
def test_uncertain_plant_methods(num, n, method, seed, params):
    plant = cs.UncertainPlant(build_vec, {"k": (0.7, 1.3), "c": (0.1, 0.3)},
                              vectorized=True)
    lo, hi = np.array([0.7, 0.1]), np.array([1.3, 0.3])
    g = call(plant.grid, num, names=("num",))
    if g.ok:
        assert g.value.ndim == 2 and g.value.shape[1] == 2
        assert np.all(g.value >= lo - 1e-15) and np.all(g.value <= hi + 1e-15)
    s = call(plant.samples, n, method=method, seed=seed,
             names=("num", "method", "seed", "distribution"))
    if s.ok:
        assert s.value.shape == (n, 2)
        assert np.all(s.value >= lo) and np.all(s.value <= hi)
    p = call(plant.as_params, params, names=("params",))
    if p.ok:
        arr = p.value
        assert arr.ndim == 2 and arr.shape[1] == 2
        assert np.all(np.isfinite(arr))
        expect = [1.0, 0.2] if params is None else params
        assert np.allclose(arr.ravel(), np.asarray(expect, float).ravel())
        w = plant.weights(arr)
        assert np.array_equal(w, np.ones(arr.shape[0]))


@fuzz_settings(30)
@given(cov=st.one_of(scalars(1e-3, 1), bad_vectors(2),
                     st.just([[1.0, 2.0], [2.0, 1.0]])),
       mean=st.one_of(st.none(), st.just({"k": 1.0}), st.just({"k": "x"}),
                      st.just({"q": 1.0}), st.just([1.0])))
def test_gaussian(cov, mean):
    g = call(cs.Gaussian, cov, mean, names=("covariance", "mean"))
    if not g.ok:
        return
    out = call(cs.UncertainPlant, build_k, {"k": (0.7, 1.3)},
               {"k": 1.0}, distribution=g.value,
               names=("covariance", "mean", "distribution"))
    if not out.ok:
        return
    c = float(np.asarray(cov, float).ravel()[0])
    m = 1.0 if mean is None else float(mean["k"])
    assert c > 0
    k = np.linspace(0.7, 1.3, 7)
    w = out.value.weights(k)
    assert np.allclose(w, np.exp(-(k - m) ** 2 / c), rtol=1e-12)


def test_as_params_bool():
    plant = cs.UncertainPlant(build_k, {"k": (0.7, 1.3)})
    out = call(plant.as_params, True, names=("params",))
    assert not out.ok


@pytest.mark.parametrize("case", [
    "nominal string", "grid nan", "grid 1.5", "nominal complex", "seed x",
    "mean list", "mean string", "cov empty", "cov shape", "F overflow"])
def test_plant_argument_types(case):
    plant = cs.UncertainPlant(build_k, {"k": (0.7, 1.3)})
    calls = {
        "Q strings": lambda: cs.residual_energy(PLANTS["ok"](), cs.ZV(1.0),
                                                Q=["a", "b"]),
        "nominal complex": lambda: cs.UncertainPlant(
            build_k, {"k": (0.7, 1.3)}, {"k": np.complex128(1 + 0j)}),
        "nominal string": lambda: cs.UncertainPlant(
            build_k, {"k": (0.7, 1.3)}, {"k": "abc"}),
        "grid nan": lambda: plant.grid(math.nan),
        "grid 1.5": lambda: plant.grid(1.5),
        "seed x": lambda: plant.samples(4, seed="x"),
        "params complex": lambda: plant.as_params([1 + 1j]),
        "mean list": lambda: cs.UncertainPlant(
            build_k, {"k": (0.7, 1.3)}, distribution=cs.Gaussian(1.0, [1.0])),
        "mean string": lambda: cs.UncertainPlant(
            build_k, {"k": (0.7, 1.3)},
            distribution=cs.Gaussian(1.0, {"k": "x"})),
        "cov empty": lambda: cs.UncertainPlant(
            build_k, {"k": (0.7, 1.3)}, distribution=cs.Gaussian([])),
        "cov complex": lambda: cs.UncertainPlant(
            build_k, {"k": (0.7, 1.3)}, distribution=cs.Gaussian(1j)),
        # Two variances for one parameter: a numpy broadcast error.
        "cov shape": lambda: cs.UncertainPlant(
            build_k, {"k": (0.7, 1.3)}, distribution=cs.Gaussian([1.0, 1.0])),
        # F ~ 1e300 is finite, but F**2 overflows: inf, silently.
        "F overflow": lambda: cs.residual_energy(
            cs.MechanicalSystem(1.0, 0.0, 1.0, 1e300), cs.ZV(1.0, 0.1)),
    }
    out = call(calls[case], names=("Q", "num", "seed", "params", "mean",
                                   "covariance", "D", "nominal", "bounds"))
    assert not out.ok or np.all(np.isfinite(out.value))
