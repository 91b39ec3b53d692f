"""The Smoother value type against independent numbers: quadrature,
direct numerical convolution, python-control simulation, and the streaming
filter, JSON and C round trips."""

import shutil
import subprocess

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

import control_shapers as cs
from control_shapers.deploy import StreamingShaper


def _frdata(frd):
    """The complex response of an FRD (``frdata`` is python-control
    0.10.2+; 0.10.1 has ``fresp``)."""
    return frd.frdata if hasattr(frd, "frdata") else frd.fresp

def _smoother():
    return cs.Smoother.from_bspline([0.0, 1.0, 3.0, 2.5, 1.0, 0.4, 0.0],
                                    1.3, degree=3, name="sm")


def _quad_pieces(func, breaks):
    return sum(quad(func, a, b, epsabs=1e-16, epsrel=1e-12, limit=400)[0]
               for a, b in zip(breaks[:-1], breaks[1:]))


def _quad_vibration(sm, wn, zeta):
    wd = wn * np.sqrt(1 - zeta ** 2)
    T = sm.duration

    def weight(t):
        return sm.kernel(t) * np.exp(-zeta * wn * (T - t))

    c = _quad_pieces(lambda t: weight(t) * np.cos(wd * t), sm.breakpoints)
    s = _quad_pieces(lambda t: weight(t) * np.sin(wd * t), sm.breakpoints)
    return np.hypot(c, s)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("wn, zeta", [(0.3, 0.0), (4.0, 0.1), (9.0, 0.02),
                                       (40.0, 0.05), (3.0, 0.6)])
def test_vibration_matches_quadrature(wn, zeta):
    sm = _smoother()
    expected = _quad_vibration(sm, wn, zeta)
    assert sm.residual_vibration(wn, zeta) == pytest.approx(expected,
                                                            rel=1e-10)


# quad reports its own rounding at the highest frequencies; the check is
# the comparison itself.
@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("w", [0.05, 1.0, 4.8, 30.0, 300.0])
def test_frequency_response_matches_quadrature(w):
    sm = _smoother()
    re = _quad_pieces(lambda t: sm.kernel(t) * np.cos(w * t), sm.breakpoints)
    im = _quad_pieces(lambda t: -sm.kernel(t) * np.sin(w * t),
                      sm.breakpoints)
    value = complex(sm(1j * w))
    assert abs(value - complex(re, im)) <= 1e-10 * abs(complex(re, im)) \
        + 1e-15
    frd = ct.frequency_response(sm, [w])
    assert complex(np.squeeze(_frdata(frd))) == value


def test_vibration_vectorised_and_validated():
    sm = _smoother()
    wn = np.linspace(1.0, 20.0, 7)
    zeta = np.array([[0.0], [0.1]])
    grid = sm.residual_vibration(wn, zeta)
    assert grid.shape == (2, 7)
    assert grid[1, 3] == pytest.approx(float(sm.residual_vibration(
        wn[3], 0.1)), rel=1e-14)
    with pytest.raises(ValueError, match="wn"):
        sm.residual_vibration(-1.0)
    with pytest.raises(ValueError, match="zeta"):
        sm.residual_vibration(1.0, 1.0)
    with pytest.raises(ct.ControlDimension):
        sm.residual_vibration(np.ones(3), np.zeros(2))


def test_unit_area_and_positive_bspline():
    sm = _smoother()
    assert sm.dcgain() == pytest.approx(1.0, rel=1e-14)
    assert _quad_pieces(sm.kernel, sm.breakpoints) == pytest.approx(1.0,
                                                                    rel=1e-12)
    t = np.linspace(0, sm.duration, 2001)
    assert np.all(sm.kernel(t) >= -1e-15)
    # Zero at both ends: the first and last B-spline coefficients.
    assert sm.kernel(0.0) == 0.0
    assert abs(sm.kernel(sm.duration * (1 - 1e-12))) < 1e-9


def _numerical_convolution(f, g, t, support):
    lo, hi = support
    return quad(lambda x: f(x) * g(t - x), lo, hi, limit=400, epsabs=1e-14,
                points=None)[0]


def test_cascade_with_smoother_matches_convolution():
    a = _smoother()
    b = cs.Smoother([0.0, 0.4, 0.7], [[0.0, 2.0, 1.0], [3.0, -1.0, -2.0]])
    c = a * b
    assert c.degree == a.degree + b.degree + 1
    assert c.duration == pytest.approx(a.duration + b.duration)
    for t in np.linspace(0.01, 1.99, 17):
        breaks = np.union1d(a.breakpoints, t - b.breakpoints)
        breaks = breaks[(breaks >= 0) & (breaks <= a.duration)]
        direct = _quad_pieces(lambda x, t=t: a.kernel(x) * b.kernel(t - x),
                              breaks)
        assert c.kernel(t) == pytest.approx(direct, rel=1e-10, abs=1e-12)
    # Products of transforms: H_c = H_a H_b.
    s = 1j * np.array([0.5, 3.0, 20.0])
    np.testing.assert_allclose(c(s), a(s) * b(s), rtol=1e-11)
    assert (b * a).allclose(c, rtol=1e-9, atol=1e-9)


def test_cascade_with_shaper_is_a_shifted_sum():
    sm = _smoother()
    zv = cs.ZV(4.0, 0.05)
    for cascade in (sm * zv, zv * sm):
        t = np.linspace(-0.1, cascade.duration + 0.1, 301)
        direct = sum(a * sm.kernel(t - ti) for a, ti in zv)
        np.testing.assert_allclose(cascade.kernel(t), direct, rtol=1e-12,
                                   atol=1e-12)
        s = 1j * np.array([0.7, 4.0, 11.0])
        np.testing.assert_allclose(cascade(s), sm(s) * zv(s), rtol=1e-11)
    v = (sm * zv).residual_vibration(4.0, 0.05)
    assert v < 1e-12


def test_scaling():
    sm = _smoother()
    assert (2.0 * sm).dcgain() == pytest.approx(2.0)
    with pytest.raises(TypeError):
        sm * "x"


def test_taps_are_interval_integrals():
    sm = _smoother()
    dt = 0.1
    delays, coefficients = sm.taps(dt)
    assert delays[0] == 1 and delays[-1] == 13
    for d, c in zip(delays, coefficients):
        lo, hi = (d - 1) * dt, min(d * dt, sm.duration)
        breaks = np.union1d([lo, hi], sm.breakpoints)
        breaks = breaks[(breaks >= lo) & (breaks <= hi)]
        assert c == pytest.approx(_quad_pieces(sm.kernel, breaks), abs=1e-14)
    assert coefficients.sum() == pytest.approx(1.0, rel=1e-14)


def test_fir_matches_forced_response_and_continuous_samples():
    sm = _smoother()
    dt = 0.05
    n = 80
    t = np.arange(n) * dt
    u = np.sin(1.3 * t) + (t > 1.0)
    fir = sm.to_tf(dt)
    y = ct.forced_response(fir, t, u).outputs
    np.testing.assert_allclose(y, sm.shape(t, u), rtol=0, atol=1e-12)
    # The exact samples of the smoothed zero-order-held command.
    for k in (5, 23, 40, 79):
        tk = t[k]

        def held(x):
            return u[int(np.floor(x / dt + 1e-12))] if x >= 0 else 0.0

        breaks = np.union1d(sm.breakpoints,
                            tk - np.arange(0, k + 1) * dt)
        breaks = breaks[(breaks >= 0) & (breaks <= min(tk, sm.duration))]
        direct = _quad_pieces(lambda x, tk=tk: sm.kernel(x) * held(tk - x),
                              breaks)
        assert y[k] == pytest.approx(direct, abs=1e-11)


def test_streaming_is_bit_identical_to_shape():
    sm = _smoother()
    dt = 0.01
    u = np.random.default_rng(3).normal(size=400)
    stream = StreamingShaper(sm, dt)
    y = np.concatenate([stream.process(u[:150]),
                        [stream.step(x) for x in u[150:151]],
                        stream.process(u[151:])])
    np.testing.assert_array_equal(y, sm.shape(np.arange(400) * dt, u))


def test_json_round_trip_is_bit_identical():
    sm = _smoother() * cs.ZV(5.0)
    back = cs.Smoother.from_json(sm.to_json(indent=2))
    np.testing.assert_array_equal(back.breakpoints, sm.breakpoints)
    np.testing.assert_array_equal(back.coefficients, sm.coefficients)
    assert back.name == sm.name


@pytest.mark.parametrize("text, match", [
    ("[]", "JSON object"), ("{", "not valid JSON"),
    ('{"format": "control_shapers.Shaper"}', "key"),
    ('{"format": "x", "version": 1, "name": null, "breakpoints": [0, 1],'
     ' "coefficients": [[1]]}', "format"),
    ('{"format": "control_shapers.Smoother", "version": 2, "name": null,'
     ' "breakpoints": [0, 1], "coefficients": [[1]]}', "version"),
    ('{"format": "control_shapers.Smoother", "version": 1, "name": null,'
     ' "breakpoints": [0, 1], "coefficients": [[true]]}', "list of numbers"),
    ('{"format": "control_shapers.Smoother", "version": 1, "name": null,'
     ' "breakpoints": [1, 0], "coefficients": [[1]]}', "increasing"),
])
def test_bad_json(text, match):
    with pytest.raises(ValueError, match=match):
        cs.Smoother.from_json(text)


CC = shutil.which("cc") or shutil.which("gcc")


@pytest.mark.skipif(CC is None, reason="no C compiler (cc or gcc) on PATH")
def test_c_header_matches_streaming_bit_for_bit(tmp_path):
    sm = _smoother()
    dt = 0.01
    (tmp_path / "sm.h").write_text(sm.to_c(dt, name="sm"))
    source = tmp_path / "driver.c"
    source.write_text("""\
#include <stdio.h>
#include "sm.h"
int main(void)
{
    sm_state state;
    double u;
    sm_init(&state);
    while (scanf("%lf", &u) == 1) {
        printf("%.17g\\n", sm_step(&state, u));
    }
    return 0;
}
""")
    exe = tmp_path / "driver"
    build = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Werror",
                            "-pedantic", str(source), "-o", str(exe)],
                           capture_output=True, text=True, timeout=60,
                           check=False)
    assert build.returncode == 0, build.stderr
    u = np.random.default_rng(8).normal(size=300)
    run = subprocess.run([str(exe)], input="\n".join(f"{x:.17g}" for x in u),
                         capture_output=True, text=True, timeout=60,
                         check=False)
    out = np.array([float(x) for x in run.stdout.split()])
    np.testing.assert_array_equal(out, StreamingShaper(sm, dt).process(u))


def test_bode_plot_and_frd():
    sm = _smoother()
    cplt = ct.bode_plot([sm, ct.tf([1], [1, 1])], omega=np.logspace(-1, 2))
    assert isinstance(cplt, ct.ControlPlot)
    frd = sm.to_frd([1.0, 2.0])
    np.testing.assert_allclose(np.squeeze(_frdata(frd)), sm(1j * np.array(
        [1.0, 2.0])), rtol=1e-15)
    with pytest.raises(TypeError, match="to_frd"):
        sm * ct.tf([1], [1, 1])


@pytest.mark.parametrize("args, error, match", [
    (([0.0], [[1.0]]), ValueError, "breakpoints"),
    (([0.0, 1.0], [[1.0], [2.0]]), ValueError, "coefficients"),
    (([1.0, 0.5], [[1.0]]), ValueError, "increasing"),
    (([-1.0, 0.5], [[1.0]]), ValueError, ">= 0"),
    (([0.0, np.inf], [[1.0]]), ValueError, "finite"),
    (([0.0, 1.0], [[np.nan]]), ValueError, "finite"),
    (([0.0, 1.0], [["a"]]), TypeError, "coefficients"),
    (([0.0, 1.0], [[1.7e308, 1.7e308]]), ValueError, "area"),
])
def test_bad_constructor(args, error, match):
    with pytest.raises(error, match=match):
        cs.Smoother(*args)


@pytest.mark.parametrize("coefficients, duration, match", [
    ([1.0, -1.0, 1.0, 1.0], 1.0, ">= 0"),
    ([0.0, 0.0, 0.0, 0.0], 1.0, "all be zero"),
    ([1.0, 1.0], 1.0, "at least"),
    ([1.0, 1.0, 1.0, 1.0], 0.0, "duration"),
])
def test_bad_bspline(coefficients, duration, match):
    with pytest.raises(ValueError, match=match):
        cs.Smoother.from_bspline(coefficients, duration)


# -- hostile inputs ------------------------------------------------------------
finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0, 1e3), min_size=1, max_size=12),
       st.floats(1e-6, 1e4), st.integers(0, 12))
def test_fuzz_bspline(coefficients, duration, degree):
    coefficients = coefficients + [0.0] * max(0, degree + 1
                                              - len(coefficients))
    if not any(c > 0 for c in coefficients):
        with pytest.raises(ValueError):
            cs.Smoother.from_bspline(coefficients, duration, degree=degree)
        return
    sm = cs.Smoother.from_bspline(coefficients, duration, degree=degree)
    assert sm.dcgain() == pytest.approx(1.0, rel=1e-9)
    w = np.array([0.1, 1.0, 10.0]) / duration
    v = sm.residual_vibration(w, 0.05)
    # A positive kernel of unit area: 0 <= V <= 1.
    assert np.all(np.isfinite(v)) and np.all(v <= 1 + 1e-9)
    assert abs(complex(sm(0.0)) - 1.0) < 1e-9


@settings(max_examples=60, deadline=None)
@given(st.lists(finite, min_size=2, max_size=5).map(sorted),
       st.lists(st.lists(finite, min_size=1, max_size=4), min_size=1,
                max_size=4))
def test_fuzz_constructor_raises_value_or_type_error(breaks, coefficients):
    try:
        sm = cs.Smoother(breaks, coefficients)
    except (ValueError, TypeError) as err:
        assert any(word in str(err) for word in ("breakpoints",
                                                  "coefficients", "area"))
        return
    assert np.isfinite(sm.dcgain())
    assert np.isfinite(sm.residual_vibration(1.0))


@settings(max_examples=40, deadline=None)
@given(st.lists(finite, min_size=1, max_size=9), st.floats(1e-9, 1e6),
       st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                 st.integers(-3, 3), st.text(max_size=2)))
def test_fuzz_polynomial_and_taps(coefficients, duration, dt):
    sm = cs.Smoother.from_polynomial(coefficients, duration)
    try:
        delays, taps = sm.taps(dt)
    except (ValueError, TypeError) as err:
        assert "dt" in str(err)
        return
    # The taps are the interval integrals: they sum to the area.
    assert delays[0] == 1 and np.all(np.diff(delays) == 1)
    assert taps.sum() == pytest.approx(sm.dcgain(), rel=1e-9,
                                       abs=1e-9 * np.abs(coefficients).sum())


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0, 1e3), min_size=4, max_size=9),
       st.floats(1e-6, 1e4), st.one_of(st.none(), st.text(max_size=8)))
def test_fuzz_json_round_trip(coefficients, duration, name):
    if not any(c > 0 for c in coefficients):
        coefficients = [1.0, *coefficients[1:]]
    sm = cs.Smoother.from_bspline(coefficients, duration, name=name) \
        * cs.Shaper([0.5, 0.5], [0.0, duration / 3])
    back = cs.Smoother.from_json(sm.to_json())
    np.testing.assert_array_equal(back.breakpoints, sm.breakpoints)
    np.testing.assert_array_equal(back.coefficients, sm.coefficients)
