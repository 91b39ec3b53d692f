"""Deployment: StreamingShaper, the JSON round trip and the C99 header."""

import json
import math
import shutil

import control as ct
import numpy as np
import pytest
from clib import C99, build_and_run
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.deploy import StreamingShaper

DT = 1e-3


def _zvd45():
    return cs.ZVD.from_hz(45.0, 0.05).digitize(DT)


def _command(n, seed=0):
    """A step, a ramp and noise: every tap sees different values."""
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    return 1.0 + 0.01 * k + rng.normal(size=n)


def _random_split(n, rng):
    """Cut points of a random split of range(n) into blocks (some empty)."""
    cuts = np.sort(rng.integers(0, n + 1, size=rng.integers(0, 12)))
    return np.split(np.arange(n), cuts)


# -- StreamingShaper ---------------------------------------------------------
def test_streaming_matches_shape():
    shaper = _zvd45()
    u = _command(200)
    t = np.arange(u.size) * DT
    stream = StreamingShaper(shaper, DT)
    np.testing.assert_allclose(stream.process(u), shaper.shape(t, u),
                               rtol=0, atol=1e-12)


def test_delays_coefficients_and_buffer():
    shaper = _zvd45()
    stream = StreamingShaper(shaper, DT)
    np.testing.assert_array_equal(stream.delays, [0, 11, 12, 22, 23])
    assert stream.delays.dtype.kind == "i"
    np.testing.assert_array_equal(stream.coefficients, shaper.amplitudes)
    assert stream.dt == DT
    assert stream.buffer_size == 24 == stream._ring.size
    with pytest.raises(ValueError):
        stream.delays[0] = 1          # read-only
    with pytest.raises(ValueError):
        stream.coefficients[0] = 1.0
    # The state does not grow with the stream.
    stream.process(np.ones(5000))
    assert stream._ring.size == 24


def test_step_response_is_the_staircase():
    # A unit step through the filter is the cumulative sum of the
    # amplitudes at the delays: the staircase sum_i A_i H(t - T_i).
    shaper = cs.Shaper([0.25, 0.5, 0.25], [0.0, 0.003, 0.006])
    stream = StreamingShaper(shaper, DT)
    y = stream.process(np.ones(8))
    np.testing.assert_allclose(y, [0.25, 0.25, 0.25, 0.75, 0.75, 0.75, 1, 1],
                               rtol=0, atol=1e-15)


def test_impulse_response_is_the_fir():
    shaper = _zvd45()
    stream = StreamingShaper(shaper, DT)
    u = np.zeros(30)
    u[0] = 1.0
    fir = shaper.to_tf(DT).num[0][0]
    np.testing.assert_array_equal(stream.process(u)[:fir.size], fir)


def test_step_equals_process_bitwise():
    shaper = _zvd45()
    u = _command(100, seed=1)
    whole = StreamingShaper(shaper, DT).process(u)
    stream = StreamingShaper(shaper, DT)
    stepped = np.array([stream.step(x) for x in u])
    np.testing.assert_array_equal(stepped, whole)


@settings(deadline=None, max_examples=50)
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(0, 120),
       which=st.sampled_from(["zvd", "ei", "cascade", "grid_sum", "single",
                              "negative"]))
def test_any_block_split_is_bit_identical(seed, n, which):
    shaper = {
        "zvd": _zvd45(),
        "ei": cs.EI.from_hz(30.0).digitize(DT),
        "cascade": (cs.ZV.from_hz(45.0) * cs.ZV.from_hz(80.0)).digitize(DT),
        # Times that are sums of grid times, with their rounding.
        "grid_sum": _zvd45() * cs.EI.from_hz(9.0).digitize(DT),
        "single": cs.Shaper([2.0], [0.0]),
        "negative": cs.Shaper([1.3, -0.6, 0.3], [0.0, 0.004, 0.009]),
    }[which]
    rng = np.random.default_rng(seed)
    u = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4)
    whole = StreamingShaper(shaper, DT).process(u)
    stream = StreamingShaper(shaper, DT)
    pieces = []
    for index in _random_split(n, rng):
        if index.size == 1 and rng.random() < 0.5:
            pieces.append([stream.step(u[index[0]])])   # a single step
        else:
            pieces.append(stream.process(u[index]))
    split = np.concatenate(pieces) if pieces else np.zeros(0)
    np.testing.assert_array_equal(split, whole)
    if n >= 2:
        t = np.arange(n) * DT
        np.testing.assert_allclose(whole, shaper.shape(t, u), rtol=0,
                                   atol=1e-12 * max(1.0, np.abs(u).max()))


def test_reset():
    shaper = _zvd45()
    u = _command(60, seed=2)
    stream = StreamingShaper(shaper, DT)
    first = stream.process(u)
    assert stream.step(0.0) != 0.0          # the state remembers u
    stream.reset()
    np.testing.assert_array_equal(stream.process(u), first)


def test_empty_block_leaves_the_state():
    shaper = _zvd45()
    u = _command(40, seed=3)
    stream = StreamingShaper(shaper, DT)
    a = stream.process(u[:17])
    assert stream.process([]).shape == (0,)
    b = stream.process(u[17:])
    np.testing.assert_array_equal(np.concatenate([a, b]),
                                  StreamingShaper(shaper, DT).process(u))


def test_integer_input_and_duck_typing():
    class Taps:
        amplitudes = (0.5, 0.5)
        times = (0.002, 0.0)                  # unsorted on purpose
    stream = StreamingShaper(Taps(), DT)
    np.testing.assert_array_equal(stream.delays, [0, 2])
    np.testing.assert_array_equal(stream.process(np.array([2, 2, 2])),
                                  [1.0, 1.0, 2.0])


def test_off_grid_error_points_to_digitize():
    zvd = cs.ZVD.from_hz(45.0)               # impulses at 11.1 and 22.2 ms
    with pytest.raises(ValueError, match=r"impulse 1 at t=0\.0111.*dt=0\.001"
                                         r".*Shaper\.digitize\(dt\)"):
        StreamingShaper(zvd, DT)
    # A time 1e-7 of a sample off the grid is off the grid.
    with pytest.raises(ValueError, match="not on the sample grid"):
        StreamingShaper(cs.Shaper([0.5, 0.5], [0.0, 0.005 + 1e-10]), DT)
    # Rounding of n * dt is on the grid.
    StreamingShaper(cs.Shaper([0.5, 0.5], [0.0, 0.011]), DT)
    StreamingShaper(cs.Shaper([1.0], [123456 * DT]), DT)


@pytest.mark.parametrize("dt, error, match", [
    (0.0, ValueError, "dt must be > 0"),
    (-1e-3, ValueError, "dt must be > 0"),
    (np.inf, ValueError, "dt must be finite"),
    (np.nan, ValueError, "dt must be finite"),
    ("0.001", TypeError, "dt must be a real number"),
    ([1e-3], TypeError, "dt must be a real number"),
    (1e-300, ValueError, "longest delay.*too long.*larger dt"),
])
def test_bad_dt(dt, error, match):
    shaper = cs.Shaper([0.5, 0.5], [0.0, 1.0])
    with pytest.raises(error, match=match):
        StreamingShaper(shaper, dt)
    with pytest.raises(error, match=match):
        shaper.to_c(dt)


def test_bad_shaper():
    with pytest.raises(TypeError, match="shaper must have 'amplitudes' and "
                                        "'times'"):
        StreamingShaper([0.5, 0.5], DT)

    class Mismatch:
        amplitudes = (1.0, 2.0)
        times = (0.0,)
    with pytest.raises(ValueError, match="same non-zero length"):
        StreamingShaper(Mismatch(), DT)


@pytest.mark.parametrize("u, error, match", [
    (np.nan, ValueError, "u must be finite"),
    (np.inf, ValueError, "u must be finite"),
    ("1", TypeError, "u must be a real number"),
    (True, TypeError, "u must be a real number"),
    (1j, TypeError, "u must be a real number"),
    (np.ones(2), ValueError, "u must be a scalar"),
])
def test_bad_step_input(u, error, match):
    stream = StreamingShaper(_zvd45(), DT)
    with pytest.raises(error, match=match):
        stream.step(u)


@pytest.mark.parametrize("block, error, match", [
    ([1.0, np.nan], ValueError, "inputs must be finite"),
    (np.ones((2, 3)), ValueError, "inputs must be one-dimensional"),
    (1.0, ValueError, "inputs must be one-dimensional.*step"),
    (["a", "b"], TypeError, "inputs must be an array of real numbers"),
    (np.array([1j, 2j]), TypeError, "inputs must be an array of real"),
    (np.array([True, False]), TypeError, "inputs must be real numbers, not booleans"),
])
def test_bad_process_input(block, error, match):
    stream = StreamingShaper(_zvd45(), DT)
    with pytest.raises(error, match=match):
        stream.process(block)
    # A rejected block does not advance the state.
    np.testing.assert_array_equal(stream._ring, 0.0)


# -- the FIR in ct.interconnect ----------------------------------------------
def test_fir_in_interconnect_matches_streaming():
    # Only to_tf(dt) as it is, renamed with ct.tf(sys, inputs=, outputs=):
    # no to_tf keywords needed.
    shaper = _zvd45()
    fir = ct.tf(shaper.to_tf(DT), inputs="r", outputs="u", name="shaper")
    plant = ct.sample_system(
        ct.tf([(2 * np.pi * 45.0) ** 2],
              [1.0, 2 * 0.05 * 2 * np.pi * 45.0, (2 * np.pi * 45.0) ** 2]),
        DT, "zoh")
    plant = ct.ss(plant, inputs="u", outputs="y", name="plant")
    closed = ct.interconnect([ct.ss(fir), plant], inputs="r",
                             outputs=["y", "u"])
    r = _command(150, seed=4)
    t = np.arange(r.size) * DT
    resp = ct.forced_response(closed, t, r)
    stream = StreamingShaper(shaper, DT)
    shaped = stream.process(r)
    np.testing.assert_allclose(resp.outputs[1], shaped, rtol=0, atol=1e-9)
    direct = ct.forced_response(plant, t, shaped)
    np.testing.assert_allclose(resp.outputs[0], direct.outputs, rtol=0,
                               atol=1e-9)


# -- JSON ----------------------------------------------------------------------
def _assert_identical(back, shaper):
    assert type(back) is cs.Shaper
    assert back.name == shaper.name
    np.testing.assert_array_equal(back.amplitudes, shaper.amplitudes)
    np.testing.assert_array_equal(back.times, shaper.times)
    np.testing.assert_array_equal(back.design_poles, shaper.design_poles)
    assert back.amplitudes.tobytes() == shaper.amplitudes.tobytes()
    assert back.times.tobytes() == shaper.times.tobytes()
    # Bit for bit, signed zeros included.
    assert back.design_poles.tobytes() == shaper.design_poles.tobytes()


@pytest.mark.parametrize("shaper", [
    cs.ZV.from_hz(45.0),
    cs.ZVD(1.3, 0.07),
    cs.EI(2.0, 0.02, vtol=0.03),
    cs.ZV(1.0) * cs.ZVD(3.7, 0.1),
    cs.ZVD.from_hz(45.0, 0.05).digitize(1e-3),
    cs.ZV.from_hz(45.0).digitize(1e-3, method="nearest"),
    cs.Shaper([1.0 / 3.0, 2.0 / 3.0], [0.0, 0.1 + 0.2], name="x*/y\n\"z\""),
    cs.Shaper([0.1], [0.0]),
    cs.from_poles([-0.1 + 1.0j, -0.3 + 3.1j]),
    cs.ZVD.from_hz(45.0, 0.05).digitize(1e-3) * cs.ZV(7.0),
], ids=["ZV", "ZVD", "EI", "cascade", "digitized", "nearest", "plain",
        "single", "two_modes", "digitized_cascade"])
def test_json_round_trip(shaper):
    text = shaper.to_json()
    back = cs.Shaper.from_json(text)
    _assert_identical(back, shaper)
    assert back.to_json() == text
    # The restored design poles drive digitize() the same way.
    if shaper.design_poles.size:
        a = shaper.digitize(7e-4)
        b = back.digitize(7e-4)
        np.testing.assert_array_equal(a.amplitudes, b.amplitudes)
    document = json.loads(shaper.to_json(indent=2))
    assert document["format"] == "control_shapers.Shaper"
    assert document["version"] == 1


def test_subclass_from_json_returns_plain_shaper():
    zv = cs.ZV(1.0)
    back = cs.ZV.from_json(zv.to_json())
    assert type(back) is cs.Shaper
    _assert_identical(back, zv)


@settings(deadline=None, max_examples=50)
@given(amplitudes=st.lists(st.floats(-1e6, 1e6, allow_nan=False,
                                     allow_subnormal=True),
                           min_size=1, max_size=8),
       data=st.data(),
       name=st.none() | st.text(max_size=12),
       poles=st.lists(st.tuples(st.floats(-1e3, 0.0),
                                st.floats(1e-3, 1e4)), max_size=3))
def test_json_round_trip_random(amplitudes, data, name, poles):
    times = data.draw(st.lists(st.floats(0.0, 1e4, allow_nan=False),
                               min_size=len(amplitudes),
                               max_size=len(amplitudes)))
    shaper = cs.Shaper(amplitudes, times, name=name)
    shaper._zeros_at = np.array([complex(re_, im_) for re_, im_ in poles])
    # The poles a shaper keeps are distinct (as _derived makes them).
    shaper = shaper.with_name(name)
    amplitudes = shaper.amplitudes
    if not abs(math.fsum(amplitudes)) > 1e-9 * math.fsum(abs(amplitudes)):
        # No steady state: a document that from_json refuses.
        with pytest.raises(ValueError, match="'amplitudes' must have a "
                                             "non-zero sum"):
            cs.Shaper.from_json(shaper.to_json())
        return
    _assert_identical(cs.Shaper.from_json(shaper.to_json()), shaper)


def _document(**changes):
    document = json.loads(cs.ZV(1.0).to_json())
    for key, value in changes.items():
        if value is _DROP:
            del document[key]
        else:
            document[key] = value
    return json.dumps(document)


_DROP = object()


@pytest.mark.parametrize("text, match", [
    ("{not json", "text is not valid JSON"),
    ("[1, 2]", "text must hold a JSON object, got list"),
    (_document(times=_DROP), "missing key.*'times'"),
    (_document(version=_DROP, name=_DROP), "missing key.*'version', 'name'"),
    (_document(amplitude=[1.0]), "unknown key.*'amplitude'"),
    (_document(format="something"), "'format' must be"),
    (_document(version=2), "'version' must be 1"),
    (_document(version="1"), "'version' must be 1"),
    (_document(version=True), "'version' must be 1"),
    (_document(name=3), "'name' must be a string or null"),
    (_document(amplitudes="0.5"), "'amplitudes' must be a list of numbers"),
    (_document(times=[0.0, "1"]), "'times' must be a list of numbers"),
    (_document(times=[0.0, True]), "'times' must be a list of numbers"),
    (_document(times=[0.0]), "same non-zero length"),
    (_document(amplitudes=[], times=[]), "same non-zero length"),
    (_document(times=[0.0, -1.0]), "'times' must be >= 0"),
    (_document(design_poles=[[1.0]]), "'design_poles' must be a list of"),
    (_document(design_poles=[1.0, 2.0]), "'design_poles' must be a list of"),
    (_document().replace("0.5", "NaN", 1), "'amplitudes' must be finite"),
    (_document().replace("0.5", "1e400", 1), "'amplitudes' must be finite"),
])
def test_bad_json(text, match):
    with pytest.raises(ValueError, match=match):
        cs.Shaper.from_json(text)


def test_json_text_type():
    with pytest.raises(TypeError, match="text must be a str"):
        cs.Shaper.from_json({"format": "control_shapers.Shaper"})
    zv = cs.ZV(1.0)
    _assert_identical(cs.Shaper.from_json(zv.to_json().encode()), zv)


def test_json_hand_written_integers():
    text = ('{"format": "control_shapers.Shaper", "version": 1, "name": null,'
            ' "amplitudes": [1, 1], "times": [0, 2], "design_poles": []}')
    back = cs.Shaper.from_json(text)
    assert back == cs.Shaper([1.0, 1.0], [0.0, 2.0])
    assert back.name is None and back.design_poles.size == 0


# -- C header ----------------------------------------------------------------
CC = shutil.which("cc") or shutil.which("gcc")


def test_c_header_text():
    shaper = _zvd45()
    header = shaper.to_c(DT, name="axis_x")
    stream = StreamingShaper(shaper, DT)
    assert header.startswith("/* axis_x.h: input shaper ZVD")
    assert "#ifndef CONTROL_SHAPERS_AXIS_X_H" in header
    assert "#define AXIS_X_NTAPS 5" in header
    assert "#define AXIS_X_BUFFER_SIZE 24L" in header
    assert "} axis_x_state;" in header
    assert "static inline void axis_x_init(axis_x_state *state)" in header
    assert ("static inline double axis_x_step(axis_x_state *state, "
            "double u)") in header
    for c in stream.coefficients:
        assert f"        {c:.17g}" in header
        assert float(f"{c:.17g}") == c
    assert "{0L, 11L, 12L, 22L, 23L}" in header


def test_c_header_sanitises_the_comment():
    shaper = cs.Shaper([1.0], [0.0], name="evil */ #error ??/")
    header = shaper.to_c(DT)
    assert header.count("*/") == header.count("/*")
    assert "??" not in header


@pytest.mark.parametrize("name, error", [
    ("1abc", ValueError), ("my-shaper", ValueError), ("double", ValueError),
    ("", ValueError), ("__x", ValueError), ("_X", ValueError),
    ("a b", ValueError), ("ä", ValueError), (3, TypeError),
])
def test_c_bad_name(name, error):
    with pytest.raises(error, match="name must be"):
        _zvd45().to_c(DT, name=name)


def test_c_off_grid():
    with pytest.raises(ValueError, match=r"impulse 1 .* not on the sample "
                                         r"grid .*Shaper\.digitize\(dt\)"):
        cs.ZVD.from_hz(45.0).to_c(DT)


def _run_c(shaper, dt, u, tmp_path, name):
    return build_and_run(CC, C99, shaper.to_c(dt, name=name), name, [u],
                         tmp_path)


@pytest.mark.skipif(CC is None, reason="no C compiler (cc or gcc) on PATH")
@pytest.mark.parametrize("which", ["zvd", "ei_cascade", "single"])
def test_c_header_compiles_and_matches_streaming(which, tmp_path):
    shaper = {
        "zvd": _zvd45(),
        "ei_cascade": (cs.EI.from_hz(30.0) * cs.ZV.from_hz(70.0)).digitize(
            5e-4),
        "single": cs.Shaper([0.75], [0.0]),
    }[which]
    dt = 5e-4 if which == "ei_cascade" else DT
    u = _command(300, seed=5)
    out = _run_c(shaper, dt, u, tmp_path, name=f"cs_{which}")
    expected = StreamingShaper(shaper, dt).process(u)
    assert out.shape == expected.shape
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
    # gcc -std=c99 does not contract a*b + c into an FMA: bit for bit.
    np.testing.assert_array_equal(out, expected)
