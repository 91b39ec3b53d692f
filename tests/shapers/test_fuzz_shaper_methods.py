"""Fuzz of the Shaper methods, StreamingShaper and digitize_residuals.

Laws checked here with numpy, not through the code under test:
``to_frd`` is ``sum A_i exp(-j w t_i)``; ``to_tf`` is the FIR with the
amplitudes at ``t_i / dt``; ``digitize`` puts the times on multiples of
``dt``, keeps the DC gain and the filter's value at the design poles;
``shape`` is the discrete convolution; ``residual_vibration`` is the
closed form; JSON round trips are bit-identical.
"""

import json
import math

import numpy as np
import pytest
from fuzzlib import (
    Outcome,
    any_kind,
    bad_scalars,
    bad_vectors,
    call,
    frd_closed_form,
    fuzz_settings,
    scalars,
    vibration,
)
from hypothesis import example, given
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.deploy import StreamingShaper

SHAPERS = {
    "ZV": cs.ZV(1.0, 0.1),
    "ZVD": cs.ZVD(2.0),
    "EI": cs.EI(1.0, 0.05),
    "plain": cs.Shaper([0.3, 0.7], [0.0, 0.25]),
    "UMZV": cs.UMZV(3.0),
    "ZV45Hz": cs.ZV.from_hz(45.0),
    "two modes": cs.from_poles([complex(-0.05, 1.0), complex(-0.2, 4.0)]),
    "cascade": cs.ZV(1.0) * cs.ZVD(3.0, 0.05),
}
NAMES = sorted(SHAPERS)
shapers = st.sampled_from(NAMES).map(SHAPERS.get)

# Sample times: valid ones and bad ones, but no tiny positive dt, whose
# filters are too long to build (to_tf(1e-15) is its own finding below).
dts = st.one_of(st.floats(1e-3, 20.0), st.sampled_from(
    [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e300, 1e-12, 1e-300,
     5e-324, "0.1", None,
     True, 1j, [0.1], np.array([0.1, 0.2])]))




def broadcastable(*values):
    try:
        np.broadcast_shapes(*(np.shape(v) for v in values))
    except ValueError:
        return False
    return True


def ragged(value):
    """True for a ragged nested list (numpy refuses to make an array)."""
    try:
        np.asarray(value)
    except ValueError:
        return True
    return False


def on_grid(times, dt, tol=1e-6):
    k = np.asarray(times) / dt
    return bool(np.all(np.abs(k - np.round(k)) <= tol * np.maximum(1, k)))


def design_poles(shaper):
    return np.asarray(shaper.design_poles)


# -- frequency domain ----------------------------------------------------------
@fuzz_settings(40)
@given(shaper=shapers, omega=st.one_of(bad_vectors(), bad_scalars()))
def test_to_frd(shaper, omega):
    out = call(shaper.to_frd, omega, names=("omega",))
    if not out.ok:
        return
    frd = out.value
    w = np.asarray(frd.omega, dtype=float)
    assert np.all(w > 0) and np.all(np.isfinite(w))
    assert np.allclose(np.sort(w), np.sort(np.asarray(omega, float).ravel()))
    assert np.allclose(frd.fresp.ravel(),
                       frd_closed_form(shaper.amplitudes, shaper.times, w),
                       rtol=1e-9, atol=1e-12)


@fuzz_settings(30)
@given(shaper=shapers, s=st.one_of(bad_vectors(), bad_scalars(),
                                   st.complex_numbers(max_magnitude=10)))
def test_call(shaper, s):
    out = call(shaper, s, names=("s",))
    if not out.ok:
        return
    sv = np.asarray(s, dtype=complex)
    expect = np.exp(-sv[..., None] * shaper.times) @ shaper.amplitudes
    assert np.allclose(out.value, expect, rtol=1e-9, atol=1e-12,
                       equal_nan=True)


@fuzz_settings(40)
@given(shaper=shapers, dt=dts,
       rounding=st.sampled_from([None, "nearest", "x", True, 1]))
def test_to_tf(shaper, dt, rounding):
    out = call(shaper.to_tf, dt, rounding=rounding, names=("dt", "rounding"))
    if not out.ok:
        return
    assert rounding in (None, "nearest"), f"rounding={rounding!r} accepted"
    H = out.value
    assert H.dt == pytest.approx(float(dt))
    num = np.asarray(H.num[0][0], float)
    den = np.asarray(H.den[0][0], float)
    # DC gain H(1) = sum A.
    assert num.sum() / den.sum() == pytest.approx(shaper.amplitudes.sum(),
                                                  rel=1e-9, abs=1e-12)
    if rounding is None:
        assert on_grid(shaper.times, float(dt), 1e-9)
        w = 0.3 / float(dt)
        z = np.exp(1j * w * float(dt))
        h = np.polyval(num, z) / np.polyval(den, z)
        assert h == pytest.approx(
            frd_closed_form(shaper.amplitudes, shaper.times, [w])[0],
            rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("dt, rounding", [(1e-15, None), (1e-15, "nearest"),
                                          (1e-300, "nearest")])
def test_to_tf_tiny_dt(dt, rounding):
    out = call(cs.ZV(1.0, 0.1).to_tf, dt, rounding=rounding,
               names=("dt", "rounding"))
    assert not out.ok


# -- digitization ------------------------------------------------------------
def shortest_half_period(shaper):
    poles = design_poles(shaper)
    if poles.size == 0:
        return math.inf
    return math.pi / np.max(np.abs(poles.imag))




def check_digitized(shaper, digital, dt, method):
    dt = float(dt)
    assert on_grid(digital.times, dt)
    assert digital.amplitudes.sum() == pytest.approx(
        shaper.amplitudes.sum(), rel=1e-9, abs=1e-12)
    assert np.all(np.isfinite(digital.amplitudes))
    if method == "split":
        if isinstance(shaper, cs.EI):
            # Documented: a nonzero value at a design pole (EI's hump) is
            # kept only approximately (test_digitize_ei_hump).
            return
        for p in design_poles(shaper):
            before = np.sum(shaper.amplitudes * np.exp(-p * shaper.times))
            after = np.sum(digital.amplitudes * np.exp(-p * digital.times))
            # The filter's value at each design pole is kept (zero stays
            # zero, EI keeps its hump).
            assert abs(after - before) <= 1e-7 * max(1.0, abs(before)), (
                f"H(p) changed from {before} to {after} at p={p}")


@fuzz_settings(40)
@given(shaper=shapers, dt=dts,
       method=st.sampled_from(["split", "nearest", "linear", "spl", None, 3]))
def test_digitize(shaper, dt, method):
    out = call(shaper.digitize, dt, method, names=("dt", "method"))
    if out.ok:
        assert method in ("split", "nearest", "linear")
        check_digitized(shaper, out.value, dt, method)


@pytest.mark.parametrize("name, dt", [("ZV", 10.0), ("ZV", 5.0),
                                      ("ZVD", 10.0), ("ZV45Hz", 0.02)])
def test_digitize_coarse(name, dt):
    shaper = SHAPERS[name]
    out = call(shaper.digitize, dt, names=("dt",))
    if out.ok:
        check_digitized(shaper, out.value, dt, "split")


def test_digitize_ei_hump():
    # Documented (Shaper.design_poles, digitize): 'split' keeps the DC gain
    # and zeros exactly, a nonzero value at a design pole (EI's hump vtol)
    # only approximately: the common DC rescale scales it a little.
    for ei, dt in [(cs.EI.from_hz(45.0, 0.05), 1e-3), (cs.EI(1.0, 0.05), 1.0)]:
        digital = ei.digitize(dt)
        assert digital.amplitudes.sum() == pytest.approx(
            ei.amplitudes.sum(), rel=1e-12)
        for p in design_poles(ei):
            before = np.sum(ei.amplitudes * np.exp(-p * ei.times))
            after = np.sum(digital.amplitudes * np.exp(-p * digital.times))
            assert abs(after - before) <= 0.1 * abs(before)


@fuzz_settings(25)
@example(shaper=SHAPERS["ZV"], dt=0.1, wn=None, zeta=None,
         methods=("nearest", "linear", "split"))
@given(shaper=shapers, dt=dts,
       wn=st.one_of(st.none(), scalars(0.1, 10)),
       zeta=st.one_of(st.none(), scalars(0, 0.5)),
       methods=st.sampled_from([("nearest", "linear", "split"), ("split",),
                                "split", (), ("bogus",), None]))
def test_digitize_residuals(shaper, dt, wn, zeta, methods):
    out = call(cs.digitize_residuals, shaper, dt, wn=wn, zeta=zeta,
               methods=methods,
               names=("dt", "wn", "zeta", "methods", "method", "shaper"))
    if not out.ok:
        return
    assert isinstance(methods, tuple), f"methods={methods!r} accepted"
    w = float(wn) if wn is not None else float(shaper.wn)
    z = (float(zeta) if zeta is not None
         else (float(shaper.zeta) if wn is None else 0.0))
    report = out.value
    assert report["continuous"] == pytest.approx(
        vibration(shaper.amplitudes, shaper.times, w, z), rel=1e-9, abs=1e-12)
    for method in methods:
        d = shaper.digitize(dt, method, wn=w, zeta=z)
        assert on_grid(d.times, float(dt))
        assert report[method] == pytest.approx(
            vibration(d.amplitudes, d.times, w, z), rel=1e-9, abs=1e-12)


# -- time domain ---------------------------------------------------------------
GRID_SHAPER = cs.Shaper([0.3, 0.5, 0.2], [0.0, 0.25, 0.5])
timepts_strategy = st.one_of(
    st.sampled_from(["grid", "unsorted", "nonuniform", "nan", "empty",
                     "one", "2d", "strings", "offset"]))


def make_timepts(kind, n):
    t = np.arange(n) * 0.125
    return {"grid": t, "unsorted": t[::-1], "offset": t + 1e6,
            "nonuniform": np.r_[t, t[-1] + 0.3], "nan": np.r_[t, np.nan],
            "empty": np.zeros(0), "one": np.zeros(1), "2d": np.c_[t, t],
            "strings": ["a"] * n}[kind]


@fuzz_settings(40)
@given(kind=timepts_strategy, n=st.integers(2, 20),
       inputs=st.one_of(st.floats(-5, 5), bad_scalars(), st.just("vector"),
                        st.just("short")))
def test_shape(kind, n, inputs):
    timepts = make_timepts(kind, n)
    if isinstance(inputs, str) and inputs in ("vector", "short"):
        rng = np.random.default_rng(n)
        inputs = rng.normal(size=n if inputs == "vector" else n - 1)
    out = call(GRID_SHAPER.shape, timepts, inputs,
               names=("timepts", "inputs"))
    if not out.ok:
        return
    assert kind in ("grid", "offset"), f"timepts {kind} accepted"
    u = np.broadcast_to(np.asarray(inputs, float), (n,))
    # y[k] = sum_i A_i u[k - T_i / dt] with u = 0 before the start.
    expect = np.zeros(n)
    for a, d in zip(GRID_SHAPER.amplitudes, [0, 2, 4]):
        expect[d:] += a * u[:max(n - d, 0)]
    assert np.allclose(out.value, expect, rtol=1e-12, atol=1e-12)


@fuzz_settings(40)
@given(shaper=shapers, wn=any_kind(), zeta=st.one_of(scalars(0, 1), any_kind()))
def test_residual_vibration(shaper, wn, zeta):
    out = call(shaper.residual_vibration, wn, zeta, names=("wn", "zeta"))
    if not out.ok:
        return
    w, z = np.broadcast_arrays(np.asarray(wn, float), np.asarray(zeta, float))
    expect = np.vectorize(lambda wi, zi: vibration(
        shaper.amplitudes, shaper.times, wi, zi), otypes=[float])(w, z)
    assert np.shape(out.value) == expect.shape
    assert np.allclose(out.value, expect, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("wn", [[True, 1.0], [1.0, np.bool_(False)]])
def test_residual_vibration_bool_wn(wn):
    # numpy reads [True, 1.0] as floats; a bool is not a frequency.
    out = call(cs.ZV(1.0).residual_vibration, wn, names=("wn",))
    assert not out.ok


def test_residual_vibration_has_no_hz_flag():
    # wn is rad/s; a hertz flag is an unknown keyword.
    out = call(cs.ZV(1.0).residual_vibration, 1.0, Hz=True, names=("Hz",))
    assert not out.ok


@fuzz_settings(25)
@example(shaper=SHAPERS["ZV"], wn=1.0, zeta=0.1, vtol=None)
@example(shaper=SHAPERS["EI"], wn=1.0, zeta=0.05, vtol=0.06)
@given(shaper=shapers, wn=st.one_of(st.floats(0.5, 5), bad_scalars()),
       zeta=scalars(0, 0.3), vtol=st.one_of(st.none(), scalars(0.01, 0.5)))
def test_insensitivity(shaper, wn, zeta, vtol):
    out = call(shaper.insensitivity, wn, zeta, vtol=vtol,
               names=("wn", "zeta", "vtol"))
    if not out.ok:
        return
    low, high = out.value
    vtol = 0.05 if vtol is None else float(vtol)
    a, t = shaper.amplitudes, shaper.times
    assert 0 <= low <= wn <= high
    assert vibration(a, t, float(wn), float(zeta)) <= vtol * (1 + 1e-6)
    for edge in (low, high):
        if 0 < edge < math.inf and edge not in (1e-3 * wn, 100 * wn):
            assert vibration(a, t, edge, float(zeta)) == pytest.approx(
                vtol, rel=1e-5)
    mid = np.linspace(low, min(high, 100 * wn), 101)[1:-1]
    v = np.array([vibration(a, t, m, float(zeta)) for m in mid])
    assert np.all(v <= vtol * (1 + 1e-4))


# -- algebra, names, export --------------------------------------------------
def operator_call(op, names):
    """An operator may also refuse with Python's own protocol error."""
    try:
        return call(op, names=names)
    except AssertionError as exc:
        if "unsupported operand type" in str(exc):
            return Outcome(error=exc)
        raise

@fuzz_settings(30)
@given(shaper=shapers, other=st.one_of(shapers, bad_scalars()),
       power=st.one_of(st.integers(-2, 4), bad_scalars()))
def test_algebra(shaper, other, power):
    omega = np.array([0.2, 1.0, 2.5])
    h = frd_closed_form(shaper.amplitudes, shaper.times, omega)
    names = ("other", "scale", "power", "n", "exponent", "factor", "shaper")
    for op in (lambda: shaper * other, lambda: other * shaper):
        out = operator_call(op, names)
        if out.ok:
            prod = out.value
            assert isinstance(prod, cs.Shaper)
            g = (frd_closed_form(other.amplitudes, other.times, omega)
                 if isinstance(other, cs.Shaper) else complex(other))
            # A product amplitude rounds to the nearest subnormal at most.
            floor = prod.amplitudes.size * np.finfo(float).smallest_subnormal
            assert np.allclose(frd_closed_form(prod.amplitudes, prod.times,
                                               omega), h * g, rtol=1e-9,
                               atol=1e-9 * np.max(np.abs(h * g)) + floor)
    out = operator_call(lambda: shaper ** power, names)
    if out.ok:
        assert int(power) == power and power >= 1
        assert np.allclose(frd_closed_form(out.value.amplitudes,
                                           out.value.times, omega),
                           h ** int(power), atol=1e-9)
    out = call(shaper.normalized, names=("amplitudes",))
    if out.ok:
        assert out.value.amplitudes.sum() == pytest.approx(1.0)
        assert np.array_equal(out.value.times, shaper.times)


def test_normalized_zero_sum():
    out = call(cs.Shaper([1.0, -1.0], [0.0, 1.0]).normalized,
               names=("amplitudes",))
    assert not out.ok


@fuzz_settings(30)
@given(shaper=shapers, name=st.sampled_from([None, "x", 5, b"x", ["x"]]),
       other=st.one_of(shapers, bad_scalars()), rtol=scalars(0, 1e-3))
def test_names_and_allclose(shaper, name, other, rtol):
    out = call(shaper.with_name, name, names=("name",))
    if out.ok:
        assert out.value.name == name and out.value == shaper
    out = call(shaper.allclose, other, rtol=rtol, names=("rtol", "other"))
    if out.ok:
        assert out.value in (True, False)
        assert out.value == (isinstance(other, cs.Shaper) and
                             len(other) == len(shaper) and
                             np.allclose(other.amplitudes, shaper.amplitudes,
                                         rtol=float(rtol), atol=1e-12) and
                             np.allclose(other.times, shaper.times,
                                         rtol=float(rtol), atol=1e-12))


def mutate_json(text, how):
    doc = json.loads(text)
    if how == "nan":
        doc["amplitudes"][0] = math.nan
    elif how == "drop":
        doc.pop("times")
    elif how == "extra":
        doc["bogus"] = 1
    elif how == "version":
        doc["version"] = 99
    elif how == "strings":
        doc["times"] = ["a"] * len(doc["times"])
    elif how == "short":
        doc["times"] = doc["times"][:-1]
    elif how == "negative":
        doc["times"] = [-1.0] * len(doc["times"])
    elif how == "list":
        return json.dumps([doc])
    elif how == "truncated":
        return text[: len(text) // 2]
    return json.dumps(doc)


@fuzz_settings(40)
@given(shaper=shapers, indent=st.sampled_from([None, 2, "x", -1]),
       how=st.sampled_from(["none", "nan", "drop", "extra", "version",
                            "strings", "short", "negative", "list",
                            "truncated", "bytes", "none-text"]))
def test_json(shaper, indent, how):
    out = call(shaper.to_json, indent=indent, names=("indent",))
    if not out.ok:
        return
    text = out.value
    if how == "bytes":
        text = text.encode()
    elif how == "none-text":
        text = None
    elif how != "none":
        text = mutate_json(text, how)
    back = call(cs.Shaper.from_json, text,
                names=("text", "amplitudes", "times", "format", "version",
                       "name", "key", "design_poles", "JSON"))
    if back.ok:
        # UTF-8 bytes are documented as read too.
        assert how in ("none", "bytes"), f"mutated document ({how}) accepted"
        b = back.value
        assert np.array_equal(b.amplitudes, shaper.amplitudes)
        assert np.array_equal(b.times, shaper.times)
        assert np.array_equal(b.design_poles, shaper.design_poles)
        assert b.name == shaper.name


@fuzz_settings(30)
@example(shaper=SHAPERS["ZV45Hz"], dt=1e-3, digitize=True, name="zv")
@given(shaper=shapers, dt=dts, digitize=st.booleans(),
       name=st.sampled_from(["shaper", "zv_1", "1abc", "", "a b", None, 5]))
def test_to_c(shaper, dt, digitize, name):
    if digitize and not isinstance(dt, float):
        return
    if digitize:
        if not 0 < dt < math.inf:
            return
        digital = call(shaper.digitize, dt, names=("dt",))
        if not digital.ok:
            return
        shaper = digital.value
    out = call(shaper.to_c, dt, name=name, names=("dt", "name", "impulse"))
    if not out.ok:
        return
    assert isinstance(name, str) and name.isidentifier()
    text = out.value
    taps = len(shaper.amplitudes)
    assert f"#define {name.upper()}_NTAPS {taps}" in text
    assert f"double {name}_step(" in text


@fuzz_settings(30)
@given(shaper=shapers, dt=dts,
       block=st.one_of(st.just("ones"), st.just("random"), bad_vectors(),
                       bad_scalars()))
def test_streaming_shaper(shaper, dt, block):
    if isinstance(dt, float) and 0 < dt < math.inf:
        digital = call(shaper.digitize, dt, names=("dt",))
        if not digital.ok:
            return
        shaper = digital.value
    out = call(StreamingShaper, shaper, dt, names=("dt", "shaper"))
    if not out.ok:
        return
    stream = out.value
    d = np.round(shaper.times / float(dt)).astype(int)
    if isinstance(block, str):
        n = 40
        u = (np.ones(n) if block == "ones"
             else np.random.default_rng(0).normal(size=n))
    else:
        u = block
    y = call(stream.process, u, names=("inputs", "u"))
    if not y.ok:
        return
    u = np.atleast_1d(np.asarray(u, float))
    assert u.ndim == 1 and np.all(np.isfinite(u))
    n = u.size
    expect = np.zeros(n)
    for a, k in zip(shaper.amplitudes, d):
        expect[k:] += a * u[:max(n - k, 0)]
    assert np.allclose(y.value, expect, rtol=1e-12, atol=1e-12)
    stream.reset()
    if n:
        assert stream.step(float(u[0])) == pytest.approx(expect[0])
    bad = call(stream.step, math.nan, names=("u",))
    assert not bad.ok


@pytest.mark.parametrize("method, arg", [
    ("to_frd", [[1.0], [2.0, 3.0]]),
    ("residual_vibration", [[1.0], [2.0, 3.]]),
    ("__call__", [[1j], [2j, 3j]])])
def test_ragged_arrays(method, arg):
    out = call(getattr(cs.ZV(1.0), method), arg, names=("omega", "wn", "s"))
    assert not out.ok


@pytest.mark.parametrize("timepts, inputs", [
    (["a", "b", "c"], 1.0), (np.arange(3.0), np.nan),
    (np.arange(3.0), [1.0, np.inf, 0.0]), (np.arange(3.0), 1j)])
def test_shape_bad_inputs(timepts, inputs):
    out = call(GRID_SHAPER.shape, timepts, inputs,
               names=("timepts", "inputs"))
    assert not out.ok


@pytest.mark.parametrize("rtol", [math.nan, "1", 1j, -1.0])
def test_allclose_tolerances(rtol):
    zv = cs.ZV(1.0)
    out = call(zv.allclose, zv, rtol=rtol, names=("rtol",))
    assert not out.ok


def test_call_overflow():
    # H(-114) = sum A exp(114 t) overflows: a complex infinity (documented),
    # no RuntimeWarning; a non-finite s is refused naming s.
    out = call(cs.EI(1.0, 0.05), -114.0, names=("s",))
    assert out.ok and not np.isfinite(out.value)
    assert not call(cs.ZV(1.0), [np.inf], names=("s",)).ok


def test_residual_vibration_shape_mismatch():
    out = call(cs.ZV(1.0).residual_vibration, [1.0, 2.0], [0.1, 0.2, 0.3],
               names=("wn", "zeta"))
    assert not out.ok


def test_ndarray_times_shaper():
    # numpy broadcasts over the shaper and returns an object array.
    out = call(lambda: np.array([2.0]) * cs.ZV(1.0), names=("other",))
    assert not out.ok or isinstance(out.value, cs.Shaper)


@pytest.mark.parametrize("indent", ["x", " ", True, -1, 1.5])
def test_to_json_refuses_bad_indent(indent):
    # json.dumps(indent='x') wrote an invalid document that from_json
    # could not read back.
    with pytest.raises((TypeError, ValueError), match="indent"):
        cs.ZV(1.0).to_json(indent=indent)
    assert cs.Shaper.from_json(cs.ZV(1.0).to_json(indent=0)) == cs.ZV(1.0)
