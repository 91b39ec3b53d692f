"""Attacks on the streaming state: copies, pickles, hostile inputs and a
shaper from an untrusted document that asks for a huge delay line."""

import copy
import json
import pickle

import numpy as np
import pytest
from fuzzlib import fuzz_settings
from hypothesis import given
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.deploy import StreamingShaper
from control_shapers.shapers._export import _MAX_BUFFER_SIZE

DT = 1e-3


def _stream():
    return StreamingShaper(cs.ZVD.from_hz(45.0, 0.05).digitize(DT), DT)


def _noise(n, seed):
    return np.random.default_rng(seed).normal(size=n)


@pytest.mark.parametrize("how", [copy.copy, copy.deepcopy,
                                 lambda s: pickle.loads(pickle.dumps(s))])
def test_copies_are_independent_filters(how):
    original = _stream()
    original.process(_noise(17, 1))
    twin = how(original)
    assert twin._ring is not original._ring
    # Each runs on from the same past; advancing one leaves the other.
    a = original.process(_noise(40, 2))
    b = twin.process(_noise(40, 3))
    c = twin.process(np.zeros(0))
    assert c.size == 0
    reference = _stream()
    reference.process(_noise(17, 1))
    np.testing.assert_array_equal(a, reference.process(_noise(40, 2)))
    reference = _stream()
    reference.process(_noise(17, 1))
    np.testing.assert_array_equal(b, reference.process(_noise(40, 3)))
    # The taps stay read-only in the copy.
    for arr in (twin.delays, twin.coefficients, twin._delays,
                twin._coefficients):
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[0] = 5


def test_step_and_process_agree_after_a_copy():
    stream = _stream()
    stream.process(_noise(30, 4))
    twin = copy.deepcopy(stream)
    u = _noise(25, 5)
    np.testing.assert_array_equal([stream.step(x) for x in u],
                                  twin.process(u))


def test_a_huge_delay_from_a_document_is_refused_before_allocation():
    # 1e9 samples of delay would be a 7.45 GiB ring buffer.
    text = json.dumps({"format": "control_shapers.Shaper", "version": 1,
                       "name": None, "amplitudes": [0.5, 0.5],
                       "times": [0.0, 1e6], "design_poles": []})
    shaper = cs.Shaper.from_json(text)
    with pytest.raises(ValueError, match=r"lasts 1000000000 samples .* more "
                                         r"than the 16777215 samples"):
        StreamingShaper(shaper, DT)
    # The largest allowed buffer is the documented one.
    assert _MAX_BUFFER_SIZE == 2 ** 24
    edge = cs.Shaper([0.5, 0.5], [0.0, (_MAX_BUFFER_SIZE - 1) * 1.0])
    assert StreamingShaper(edge, 1.0).buffer_size == _MAX_BUFFER_SIZE
    with pytest.raises(ValueError, match="more than the"):
        StreamingShaper(cs.Shaper([0.5, 0.5], [0.0, _MAX_BUFFER_SIZE * 1.0]),
                        1.0)


def test_to_c_refuses_the_delays_a_streaming_shaper_refuses():
    # One bound for both: the header's ring buffer is no longer than the
    # Python filter's.
    edge = cs.Shaper([0.5, 0.5], [0.0, (_MAX_BUFFER_SIZE - 1) * 1.0])
    header = edge.to_c(1.0, name="edge")
    assert f"#define EDGE_BUFFER_SIZE {_MAX_BUFFER_SIZE}" in header
    for samples in (_MAX_BUFFER_SIZE, 2 ** 31 - 2, 10 ** 9):
        long = cs.Shaper([0.5, 0.5], [0.0, samples * 1.0])
        with pytest.raises(ValueError, match=f"lasts {samples} samples .* "
                                             r"more than the 16777215"):
            long.to_c(1.0)
        with pytest.raises(ValueError, match="more than the 16777215"):
            StreamingShaper(long, 1.0)
    # A scheduled shaper's cells obey the same bound.
    with pytest.raises(ValueError, match="more than the 16777215"):
        cs.ScheduledShaper([0.0, 1.0, 2.0], [
            cs.ZV(1.0).digitize(1.0),
            cs.Shaper([0.5, 0.5], [0.0, _MAX_BUFFER_SIZE * 1.0])]).to_c(1.0)


@pytest.mark.parametrize("u, error, match", [
    (2 ** 1100, ValueError, "u must be finite"),
    (-(10 ** 400), ValueError, "u must be finite"),
    (float("inf"), ValueError, "u must be finite"),
    (np.float64("nan"), ValueError, "u must be finite"),
    ([1.0], TypeError, "u must be a real number"),
    (np.ones(2), ValueError, "u must be a scalar"),
    ("1", TypeError, "u must be a real number"),
    (1j, TypeError, "u must be a real number"),
    (None, TypeError, "u must be a real number"),
])
def test_hostile_step_inputs(u, error, match):
    stream = _stream()
    with pytest.raises(error, match=match):
        stream.step(u)


@pytest.mark.parametrize("block, error, match", [
    ([1.0, [2.0, 3.0]], ValueError, "inputs must be a rectangular"),
    ([[1.0, 2.0], [3.0]], ValueError, "inputs must be a rectangular"),
    ([2 ** 1100, 1.0], TypeError, "inputs must be an array of real"),
    ([1.0, float("inf")], ValueError, "inputs must be finite"),
    ([[1.0, 2.0]], ValueError, "inputs must be one-dimensional"),
    (np.ones((2, 2)), ValueError, "inputs must be one-dimensional"),
    (["a", "b"], TypeError, "inputs must be an array of real"),
    ([1.0, True], TypeError, "inputs must be real numbers, not booleans"),
    (3.0, ValueError, "inputs must be one-dimensional"),
])
def test_hostile_process_inputs(block, error, match):
    stream = _stream()
    stream.process(_noise(5, 6))
    before = stream._ring.copy(), stream._head
    with pytest.raises(error, match=match):
        stream.process(block)
    # A refused block leaves the state as it was.
    np.testing.assert_array_equal(stream._ring, before[0])
    assert stream._head == before[1]


_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(),
    st.integers(-10 ** 400, 10 ** 400), st.booleans(), st.none(),
    st.text(max_size=3), st.complex_numbers(),
    st.lists(st.floats(-1e6, 1e6), max_size=3))


@fuzz_settings(max_examples=150)
@given(value=_VALUES)
def test_step_takes_a_finite_number_or_refuses(value):
    stream = _stream()
    try:
        y = stream.step(value)
    except (ValueError, TypeError) as err:
        assert str(err).startswith("u ")
        return
    # y[0] = c_0 u (the other taps see the zero past).
    assert y == stream.coefficients[0] * float(value)


@fuzz_settings(max_examples=150)
@given(block=st.lists(_VALUES, max_size=6) | st.lists(
    st.lists(st.floats(-1e3, 1e3), max_size=3), max_size=3))
def test_process_takes_a_finite_vector_or_refuses(block):
    stream = _stream()
    try:
        y = stream.process(block)
    except (ValueError, TypeError) as err:
        assert str(err).startswith("inputs ")
        return
    u = np.asarray(block, dtype=float)
    # The first samples of a ZVD on a zero past: only the first tap.
    np.testing.assert_array_equal(y, stream.coefficients[0] * u)
