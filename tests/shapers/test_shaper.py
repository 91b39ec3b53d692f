"""Tests of control_shapers.shapers.shaper.Shaper, the impulse-sequence value type.

Numbers are checked against analytic results (closed-form residual
vibration and insensitivity bands, analytic free responses of a
second-order mode, shaped ramps) and against python-control
(``ct.forced_response`` of the FIR filter from ``to_tf``).  Property laws
use hypothesis with the deterministic profile of ``tests/conftest.py``.
"""

import math
import warnings

import control as ct
import numpy as np
import pytest
import scipy.linalg
from hypothesis import assume, given
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers import Shaper

# -- strategies ----------------------------------------------------------------

AMPLITUDES = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False,
                       allow_subnormal=False)
# Times on the dyadic grid k / 8 s: exact in binary, so sums are exact and
# every cascade time is a multiple of DT exactly.
DT = 0.125
GRID_TIMES = st.integers(0, 80).map(lambda k: k * DT)
# Continuous times in [0, 10] s.
CONTINUOUS_TIMES = st.floats(0.0, 10.0, allow_nan=False, allow_infinity=False,
                             allow_subnormal=False)
# Continuous times rounded to 1 us: sums of different ones differ by >= 1 us
# up to rounding, so merging in cascades never depends on the grouping.
MICRO_TIMES = CONTINUOUS_TIMES.map(lambda t: round(t, 6))
WN = st.floats(0.1, 10.0, allow_nan=False, allow_infinity=False)
ZETA = st.floats(0.0, 0.9, allow_nan=False, allow_infinity=False)


@st.composite
def shapers(draw, times=GRID_TIMES, amplitudes=AMPLITUDES, max_size=5):
    """Small random shapers: 1 to `max_size` impulses."""
    n = draw(st.integers(1, max_size))
    amps = draw(st.lists(amplitudes, min_size=n, max_size=n))
    ts = draw(st.lists(times, min_size=n, max_size=n))
    return Shaper(amps, ts)


def _scale(shaper):
    """Sum of the absolute amplitudes (for absolute tolerances)."""
    return float(np.abs(shaper.amplitudes).sum()) + 1.0


def _bound(shaper, s):
    """``sum |A_i exp(-s T_i)|``: the size of the terms summed in H(s)."""
    s = np.asarray(s, dtype=complex)
    return np.abs(np.exp(-s[..., None] * shaper.times)) @ np.abs(
        shaper.amplitudes)


def _frd_response(frd):
    """SISO frequency response data of an FRD (0.10.1 and 0.10.2 names)."""
    data = frd.frdata if hasattr(frd, "frdata") else frd.fresp
    return np.asarray(data)[0, 0]


def _free_vibration_ratio(shaper, wn, zeta):
    """Residual vibration from the mode's analytic response, not shaper.py.

    The impulse sequence drives ``wn**2 / (s**2 + 2 zeta wn s + wn**2)``,
    whose impulse response is ``g(t) = wn**2 / wd exp(-sigma t) sin(wd t)``.
    At the last impulse the output and its rate are ``y = sum_i A_i g(T_n -
    T_i)`` and ``v = sum_i A_i g'(T_n - T_i)``.  The free response from
    ``(y, v)`` is ``exp(-sigma t) (y cos wd t + (v + sigma y) / wd sin wd
    t)``, of envelope amplitude ``hypot(y, (v + sigma y) / wd)``; the
    unshaped (unit impulse) envelope at t = 0 is ``wn**2 / wd``.
    """
    sigma = zeta * wn
    wd = wn * math.sqrt(1 - zeta ** 2)
    lag = shaper.times[-1] - shaper.times
    decay = np.exp(-sigma * lag) * wn ** 2 / wd
    y = shaper.amplitudes @ (decay * np.sin(wd * lag))
    v = shaper.amplitudes @ (decay * (wd * np.cos(wd * lag)
                                      - sigma * np.sin(wd * lag)))
    return math.hypot(y, (v + sigma * y) / wd) / (wn ** 2 / wd)


def _state_space_vibration_ratio(shaper, wn, zeta):
    """The same ratio with the state propagated by a matrix exponential."""
    a = np.array([[0.0, 1.0], [-wn ** 2, -2 * zeta * wn]])
    b = np.array([0.0, wn ** 2])
    tn = shaper.times[-1]
    y, v = sum(amp * scipy.linalg.expm(a * (tn - t)) @ b for amp, t in shaper)
    sigma = zeta * wn
    wd = wn * math.sqrt(1 - zeta ** 2)
    return math.hypot(y, (v + sigma * y) / wd) / (wn ** 2 / wd)


# -- construction and validation ---------------------------------------------

class TestConstruction:

    def test_basic_attributes(self):
        s = Shaper([0.25, 0.75], [0.0, 2.0], name="test")
        np.testing.assert_array_equal(s.amplitudes, [0.25, 0.75])
        np.testing.assert_array_equal(s.times, [0.0, 2.0])
        assert s.amplitudes.dtype == float and s.times.dtype == float
        assert s.amplitudes.ndim == 1 and s.times.ndim == 1
        assert s.name == "test"
        assert s.duration == 2.0 and isinstance(s.duration, float)
        assert len(s) == 2

    def test_default_name_is_none(self):
        assert Shaper([1.0], [0.0]).name is None

    def test_scalars_and_int_lists_accepted(self):
        s = Shaper(1, 0)
        assert len(s) == 1 and s.duration == 0.0
        assert s.amplitudes.dtype == float
        s = Shaper((1, 2), np.array([3, 4]))
        np.testing.assert_array_equal(s.times, [3.0, 4.0])

    def test_first_time_need_not_be_zero(self):
        s = Shaper([1.0], [2.5])
        assert s.duration == 2.5
        np.testing.assert_array_equal(s.times, [2.5])

    def test_sorted_by_time(self):
        s = Shaper([1.0, 2.0, 3.0], [2.0, 0.0, 1.0])
        np.testing.assert_array_equal(s.times, [0.0, 1.0, 2.0])
        np.testing.assert_array_equal(s.amplitudes, [2.0, 3.0, 1.0])

    def test_equal_times_merge(self):
        s = Shaper([1.0, 2.0, 3.0, 4.0], [1.0, 0.0, 1.0, 0.0])
        np.testing.assert_array_equal(s.times, [0.0, 1.0])
        np.testing.assert_array_equal(s.amplitudes, [6.0, 4.0])
        assert len(s) == 2

    def test_nearly_equal_times_merge(self):
        # Cascades produce equal times up to rounding: those are one impulse.
        s = Shaper([1.0, 1.0], [3.0, 3.0 + 1e-13])
        assert len(s) == 1
        assert s.amplitudes[0] == 2.0 and s.times[0] == 3.0

    def test_distinct_times_not_merged(self):
        s = Shaper([1.0, 1.0], [3.0, 3.0 + 1e-8])
        assert len(s) == 2

    def test_merge_to_zero_amplitude_keeps_impulse(self):
        s = Shaper([1.0, -1.0], [1.0, 1.0])
        np.testing.assert_array_equal(s.amplitudes, [0.0])
        np.testing.assert_array_equal(s.times, [1.0])

    def test_input_arrays_are_copied(self):
        amps = np.array([0.5, 0.5])
        times = np.array([0.0, 1.0])
        s = Shaper(amps, times)
        amps[0] = 7.0
        times[1] = 9.0
        np.testing.assert_array_equal(s.amplitudes, [0.5, 0.5])
        np.testing.assert_array_equal(s.times, [0.0, 1.0])
        assert amps.flags.writeable  # the caller's arrays are untouched

    @given(shapers(times=CONTINUOUS_TIMES))
    def test_invariants(self, s):
        assert s.amplitudes.shape == s.times.shape == (len(s),)
        assert 1 <= len(s) <= 5
        assert np.all(np.diff(s.times) > 0)
        assert np.all(s.times >= 0)
        assert s.duration == s.times[-1]

    @given(st.lists(st.tuples(AMPLITUDES, GRID_TIMES), min_size=1,
                    max_size=6))
    def test_sorting_and_merging_preserve_the_filter(self, pairs):
        amps, times = zip(*pairs)
        s = Shaper(amps, times)
        assert len(s) == len(set(times))
        for t in set(times):
            expected = sum(a for a, tt in pairs if tt == t)
            got = s.amplitudes[s.times == t]
            np.testing.assert_allclose(got, [expected], rtol=1e-12,
                                       atol=1e-12)

    @pytest.mark.parametrize("amps, times, match", [
        ([1.0, 2.0], [0.0], "same length"),
        ([1.0], [0.0, 1.0], "same length"),
        ([], [], "amplitudes must hold at least one impulse"),
        ([1.0], [], "times must hold at least one impulse"),
        ([np.nan], [0.0], "amplitudes must be finite"),
        ([np.inf, 1.0], [0.0, 1.0], "amplitudes must be finite"),
        ([1.0], [np.nan], "times must be finite"),
        ([1.0, 1.0], [0.0, -np.inf], "times must be finite"),
        ([1.0, 1.0], [0.0, -0.5], r"times must be >= 0"),
        ([[1.0, 2.0]], [0.0, 1.0], "amplitudes must be one-dimensional"),
        ([1.0, 2.0], [[0.0], [1.0]], "times must be one-dimensional"),
    ])
    def test_bad_values(self, amps, times, match):
        with pytest.raises(ValueError, match=match):
            Shaper(amps, times)

    @pytest.mark.parametrize("amps, times, match", [
        ([1.0, [2.0, 3.0]], [0.0, 1.0], "amplitudes must be an array of real"),
        ([1.0], ["abc"], "times must be an array of real"),
        ([1j], [0.0], "amplitudes must be an array of real"),
        ([1.0], [object()], "times must be an array of real"),
    ])
    def test_bad_types(self, amps, times, match):
        with pytest.raises(TypeError, match=match):
            Shaper(amps, times)

    @pytest.mark.parametrize("name", [3, b"bytes", ["zv"], 1.5])
    def test_bad_name_type(self, name):
        with pytest.raises(TypeError, match="name must be a string"):
            Shaper([1.0], [0.0], name=name)

    def test_name_is_keyword_only(self):
        with pytest.raises(TypeError):
            Shaper([1.0], [0.0], "zv")

    def test_complex_ndarray_rejected(self):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with pytest.raises(TypeError, match="amplitudes"):
                Shaper(np.array([1.0 + 2.0j]), [0.0])

    def test_string_amplitudes_rejected(self):
        with pytest.raises(TypeError, match="amplitudes"):
            Shaper(["0.5", "0.5"], [0.0, 1.0])


# -- immutability ---------------------------------------------------------------

class TestImmutability:

    def test_arrays_are_read_only(self):
        s = cs.ZV(1.0)
        assert not s.amplitudes.flags.writeable
        assert not s.times.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            s.amplitudes[0] = 1.0
        with pytest.raises(ValueError, match="read-only"):
            s.times[1] = 1.0
        with pytest.raises(ValueError, match="read-only"):
            s.amplitudes *= 2

    @pytest.mark.parametrize("attr", ["amplitudes", "times", "name",
                                      "duration"])
    def test_attributes_cannot_be_set(self, attr):
        s = Shaper([0.5, 0.5], [0.0, 1.0], name="a")
        with pytest.raises(AttributeError):
            setattr(s, attr, [1.0, 2.0])
        assert s == Shaper([0.5, 0.5], [0.0, 1.0])
        assert s.name == "a"

    def test_derived_shapers_are_read_only(self):
        s = Shaper([0.5, 0.5], [0.0, 1.0])
        for derived in (s * s, 2 * s, s ** 3, s.normalized(),
                        s.with_name("x")):
            assert not derived.amplitudes.flags.writeable
            assert not derived.times.flags.writeable

    def test_operations_do_not_mutate(self):
        s = Shaper([0.5, 0.5], [0.0, 1.0], name="a")
        _ = (s * s, 3 * s, s ** 2, s.normalized(), s.with_name("b"),
             s(1j), s.shape([0.0, 1.0, 2.0]), s.to_tf(1.0))
        np.testing.assert_array_equal(s.amplitudes, [0.5, 0.5])
        np.testing.assert_array_equal(s.times, [0.0, 1.0])
        assert s.name == "a"

    def test_setflags_cannot_unlock(self):
        s = Shaper([0.5, 0.5], [0.0, 1.0])
        try:
            s.amplitudes.setflags(write=True)
            s.amplitudes[0] = 9.0
        except ValueError:
            pass
        np.testing.assert_array_equal(s.amplitudes, [0.5, 0.5])


# -- printing, iteration, naming -------------------------------------------

class TestRepresentation:

    def test_repr(self):
        s = Shaper([0.5, 0.5], [0.0, 1.0], name="half")
        text = repr(s)
        assert text.startswith("Shaper(")
        assert "name='half'" in text
        assert "0.5" in text and "1." in text
        assert "name=" not in repr(s.with_name(None))

    def test_repr_evaluates_back(self):
        for s in (Shaper([0.5, 0.5], [0.0, 1.0], name="half"),
                  Shaper([1.0, -2.0, 1.5], [0.0, 0.25, 3.0])):
            back = eval(repr(s), {"Shaper": Shaper})
            assert back == s and back.name == s.name

    def test_repr_of_family_shaper(self):
        text = repr(cs.ZV(1.0))
        assert "name='ZV'" in text and "3.141593" in text

    def test_str_is_a_table(self):
        s = Shaper([0.25, 0.75], [0.0, 2.5], name="mine")
        lines = str(s).splitlines()
        assert lines[0] == "mine: 2 impulse(s), duration 2.5 s"
        assert "time [s]" in lines[1] and "amplitude" in lines[1]
        assert len(lines) == 2 + len(s)
        assert lines[2].split() == ["0", "0.000000", "0.250000"]
        assert lines[3].split() == ["1", "2.500000", "0.750000"]

    def test_str_unnamed(self):
        text = str(Shaper([1.0, 2.0, 3.0], [0.0, 1.0, 2.0]))
        assert text.startswith("Shaper: 3 impulse(s), duration 2 s")

    def test_iter_yields_float_pairs(self):
        s = Shaper([0.25, 0.75], [2.0, 0.0])
        pairs = list(s)
        assert pairs == [(0.75, 0.0), (0.25, 2.0)]
        assert all(type(a) is float and type(t) is float for a, t in pairs)
        amps, times = zip(*s)
        assert amps == (0.75, 0.25) and times == (0.0, 2.0)

    def test_with_name(self):
        s = Shaper([0.5, 0.5], [0.0, 1.0], name="a")
        b = s.with_name("b")
        assert b.name == "b" and s.name == "a"
        assert b == s and b is not s
        assert s.with_name(None).name is None
        with pytest.raises(TypeError, match="name must be a string"):
            s.with_name(42)


# -- equality -----------------------------------------------------------------

class TestEquality:

    def test_equal_within_tolerance(self):
        a = Shaper([0.5, 0.5], [0.0, 1.0])
        assert a == Shaper([0.5 + 1e-14, 0.5], [0.0, 1.0 + 1e-13])
        assert not (a != Shaper([0.5 + 1e-14, 0.5], [0.0, 1.0]))

    @pytest.mark.parametrize("other", [
        Shaper([0.5, 0.6], [0.0, 1.0]),
        Shaper([0.5, 0.5], [0.0, 1.001]),
        Shaper([0.5, 0.5, 0.0], [0.0, 1.0, 2.0]),
        Shaper([1.0], [0.0]),
    ])
    def test_not_equal(self, other):
        a = Shaper([0.5, 0.5], [0.0, 1.0])
        assert a != other and not (a == other)
        assert not a.allclose(other)

    def test_name_is_ignored(self):
        assert Shaper([1.0], [0.0], name="x") == Shaper([1.0], [0.0], name="y")

    def test_family_equals_plain_shaper(self):
        zv = cs.ZV(1.0)
        assert zv == Shaper([0.5, 0.5], [0.0, np.pi])
        assert Shaper([0.5, 0.5], [0.0, np.pi]) == zv

    @pytest.mark.parametrize("other", [1, 1.0, "ZV", None, [0.5, 0.5],
                                       np.array([0.5, 0.5])])
    def test_non_shaper(self, other):
        s = Shaper([0.5, 0.5], [0.0, 1.0])
        assert s.__eq__(other) is NotImplemented
        assert not s.allclose(other)
        if not isinstance(other, np.ndarray):  # numpy compares elementwise
            assert (s == other) is False
            assert (s != other) is True

    def test_allclose_tolerances(self):
        a = Shaper([1.0, 1.0], [0.0, 1.0])
        b = Shaper([1.001, 1.0], [0.0, 1.0])
        assert not a.allclose(b)
        assert a.allclose(b, rtol=1e-2)
        assert a.allclose(b, rtol=0, atol=2e-3)

    def test_unhashable(self):
        with pytest.raises(TypeError, match="unhashable"):
            hash(Shaper([1.0], [0.0]))
        with pytest.raises(TypeError):
            {Shaper([1.0], [0.0])}


# -- algebra -----------------------------------------------------------------

class TestAlgebra:

    def test_cascade_example(self):
        half = Shaper([0.5, 0.5], [0.0, 1.0])
        np.testing.assert_allclose((half * half).amplitudes, [0.25, 0.5, 0.25])
        np.testing.assert_allclose((half * half).times, [0.0, 1.0, 2.0])

    def test_cascade_convolution(self):
        a = Shaper([1.0, 2.0], [0.0, 0.5])
        b = Shaper([3.0, -1.0], [1.0, 2.0])
        c = a * b
        np.testing.assert_allclose(c.times, [1.0, 1.5, 2.0, 2.5])
        np.testing.assert_allclose(c.amplitudes, [3.0, 6.0, -1.0, -2.0])
        assert type(c) is Shaper

    def test_zv_squared_is_zvd(self):
        for zeta in (0.0, 0.1, 0.5):
            assert cs.ZV(2.0, zeta) * cs.ZV(2.0, zeta) == cs.ZVD(2.0, zeta)
            assert cs.ZV(2.0, zeta) ** 2 == cs.ZVD(2.0, zeta)
            assert len(cs.ZV(2.0, zeta) ** 2) == 3

    def test_cascade_names(self):
        a = Shaper([1.0], [0.0], name="a")
        b = Shaper([1.0], [1.0], name="b")
        u = Shaper([1.0], [1.0])
        assert (a * b).name == "a*b"
        assert (b * a).name == "b*a"
        assert (a * u).name is None and (u * a).name is None
        assert (cs.ZV(1.0) * cs.ZV(1.0)).name == "ZV*ZV"

    @pytest.mark.parametrize("c", [2, 2.5, -1.0, 0.0, np.float64(3.0),
                                   np.int64(2)])
    def test_scalar_multiplication(self, c):
        s = Shaper([0.5, 0.25], [0.0, 1.0], name="s")
        for scaled in (c * s, s * c):
            assert type(scaled) is Shaper
            np.testing.assert_allclose(scaled.amplitudes,
                                       float(c) * s.amplitudes)
            np.testing.assert_array_equal(scaled.times, s.times)
            assert scaled.name == "s"

    @pytest.mark.parametrize("c", [1j, [1.0, 2.0], None, object()])
    def test_bad_multiplication(self, c):
        s = Shaper([0.5, 0.5], [0.0, 1.0])
        with pytest.raises(TypeError):
            s * c
        with pytest.raises(TypeError):
            c * s

    def test_nonfinite_scalar(self):
        with pytest.raises(ValueError, match="amplitudes must be finite"):
            np.nan * Shaper([1.0], [0.0])

    def test_multiply_by_string(self):
        with pytest.raises(TypeError):
            Shaper([1.0], [0.0]) * "x"

    def test_pow(self):
        zv = cs.ZV(1.0)
        assert zv ** 1 == zv and (zv ** 1).name == "ZV"
        assert zv ** 3 == zv * zv * zv == cs.ZVDD(1.0)
        assert (zv ** 3).name == "(ZV)^3"
        assert (Shaper([0.5, 0.5], [0.0, 1.0]) ** 2).name is None
        assert zv ** np.int64(2) == cs.ZVD(1.0)
        np.testing.assert_allclose((zv ** 4).amplitudes,
                                   np.array([1, 4, 6, 4, 1]) / 16)

    @pytest.mark.parametrize("n, exc, match", [
        (0, ValueError, "n must be >= 1"),
        (-2, ValueError, "n must be >= 1"),
        (1.5, TypeError, "n must be an integer"),
        (2.0, TypeError, "n must be an integer"),
        (True, TypeError, "n must be an integer"),
    ])
    def test_bad_pow(self, n, exc, match):
        with pytest.raises(exc, match=match):
            cs.ZV(1.0) ** n

    def test_normalized(self):
        s = Shaper([1.0, 3.0], [0.0, 2.0], name="n")
        n = s.normalized()
        np.testing.assert_allclose(n.amplitudes, [0.25, 0.75])
        np.testing.assert_array_equal(n.times, s.times)
        assert n.name == "n"
        neg = Shaper([-1.0, -1.0], [0.0, 1.0]).normalized()
        np.testing.assert_allclose(neg.amplitudes, [0.5, 0.5])

    @pytest.mark.parametrize("amps, times", [
        ([1.0, -1.0], [0.0, 1.0]),
        ([0.0], [0.0]),
        ([0.5, -1.0, 0.5], [0.0, 1.0, 2.0]),
        ([1.0, -1.0], [2.0, 2.0]),
    ])
    def test_normalized_zero_sum(self, amps, times):
        with pytest.raises(ValueError, match="amplitudes sum to zero"):
            Shaper(amps, times).normalized()

    # -- property laws --------------------------------------------------------
    @given(shapers(), shapers(), shapers())
    def test_cascade_associative_grid(self, a, b, c):
        assert ((a * b) * c).allclose(a * (b * c))

    @given(shapers(times=MICRO_TIMES), shapers(times=MICRO_TIMES),
           shapers(times=MICRO_TIMES))
    def test_cascade_associative_continuous(self, a, b, c):
        assert ((a * b) * c).allclose(a * (b * c))

    @given(shapers(times=CONTINUOUS_TIMES), shapers(times=CONTINUOUS_TIMES))
    def test_cascade_commutative(self, a, b):
        assert (a * b).allclose(b * a)
        assert (a * b) == (b * a)

    @given(shapers(times=CONTINUOUS_TIMES), shapers(times=CONTINUOUS_TIMES))
    def test_cascade_duration_adds(self, a, b):
        c = a * b
        np.testing.assert_allclose(c.duration, a.duration + b.duration,
                                   rtol=1e-15, atol=0)
        assert len(c) <= len(a) * len(b)
        np.testing.assert_allclose(c.amplitudes.sum(),
                                   a.amplitudes.sum() * b.amplitudes.sum(),
                                   rtol=1e-12, atol=1e-12 * _scale(a)
                                   * _scale(b))

    @given(shapers(times=CONTINUOUS_TIMES))
    def test_cascade_identity(self, a):
        assert a * Shaper([1.0], [0.0]) == a
        assert Shaper([1.0], [0.0]) * a == a

    @given(shapers(), st.integers(1, 3))
    def test_pow_is_repeated_cascade(self, a, n):
        expected = a
        for _ in range(n - 1):
            expected = expected * a
        assert (a ** n).allclose(expected)

    @given(shapers(times=CONTINUOUS_TIMES))
    def test_normalized_sums_to_one(self, s):
        total = s.amplitudes.sum()
        assume(abs(total) > 1e-3)
        n = s.normalized()
        np.testing.assert_allclose(n.amplitudes.sum(), 1.0, rtol=1e-12)
        np.testing.assert_array_equal(n.times, s.times)
        np.testing.assert_allclose(n.amplitudes * total, s.amplitudes,
                                   rtol=1e-12, atol=1e-15)
        assert n.normalized() == n

    @given(st.lists(st.integers(-16, 16).map(lambda k: k / 8), min_size=1,
                    max_size=4), st.lists(GRID_TIMES, min_size=5, max_size=5))
    def test_normalized_zero_sum_raises(self, amps, times):
        amps = amps + [-sum(amps)]  # exact in binary: the sum is exactly 0
        s = Shaper(amps, times[:len(amps)])
        with pytest.raises(ValueError, match="amplitudes sum to zero"):
            s.normalized()

    @given(shapers(times=CONTINUOUS_TIMES),
           st.floats(-3, 3, allow_nan=False).filter(lambda c: abs(c) > 1e-3))
    def test_scaling_commutes_with_cascade(self, a, c):
        b = cs.ZV(1.3, 0.05)
        assert ((c * a) * b).allclose(c * (a * b))


# -- frequency domain ----------------------------------------------------------

class TestFrequencyDomain:

    def test_call_scalar(self):
        s = Shaper([0.5, 0.5], [0.0, 1.0])
        value = s(1j * np.pi)
        assert isinstance(value, complex)
        np.testing.assert_allclose(value, 0.0, atol=1e-15)
        assert s(0) == pytest.approx(1.0)
        np.testing.assert_allclose(s(2.0), 0.5 + 0.5 * np.exp(-2.0))

    def test_call_broadcasts(self):
        s = Shaper([0.2, 0.3, 0.5], [0.0, 0.7, 1.9])
        z = (np.linspace(-1, 1, 6)[:, None]
             + 1j * np.linspace(-5, 5, 4)[None, :])
        values = s(z)
        assert values.shape == z.shape
        expected = sum(a * np.exp(-z * t) for a, t in s)
        np.testing.assert_allclose(values, expected, rtol=1e-13)
        assert s(np.array([1j, 2j])).shape == (2,)
        assert s([[[1j]]]).shape == (1, 1, 1)

    def test_zv_has_zero_at_mode_poles(self):
        wn, zeta = 2.0, 0.2
        zv = cs.ZV(wn, zeta)
        pole = -zeta * wn + 1j * wn * np.sqrt(1 - zeta ** 2)
        np.testing.assert_allclose(zv(pole), 0.0, atol=1e-14)
        np.testing.assert_allclose(zv(np.conj(pole)), 0.0, atol=1e-14)

    @given(shapers(times=CONTINUOUS_TIMES), shapers(times=CONTINUOUS_TIMES),
           st.floats(-0.5, 0.5), st.floats(-10, 10))
    def test_cascade_evaluates_to_product(self, a, b, sigma, omega):
        s = complex(sigma, omega)
        atol = 1e-12 * (_bound(a, s) + 1) * (_bound(b, s) + 1) * 25
        np.testing.assert_allclose((a * b)(s), a(s) * b(s), rtol=1e-10,
                                   atol=atol)

    @given(shapers(times=CONTINUOUS_TIMES),
           st.floats(-3, 3, allow_nan=False), st.floats(-10, 10))
    def test_scaling_evaluates_to_product(self, a, c, omega):
        s = 1j * omega
        np.testing.assert_allclose((c * a)(s), c * a(s), rtol=1e-12,
                                   atol=1e-13 * _scale(a))

    @given(shapers(times=CONTINUOUS_TIMES))
    def test_to_frd_is_exact(self, s):
        omega = np.logspace(-2, 2, 17)
        frd = s.to_frd(omega)
        assert isinstance(frd, ct.FrequencyResponseData)
        assert frd.ninputs == 1 and frd.noutputs == 1
        np.testing.assert_array_equal(frd.omega, omega)
        np.testing.assert_array_equal(_frd_response(frd), s(1j * omega))

    def test_to_frd_names(self):
        s = Shaper([0.5, 0.5], [0.0, 1.0], name="half")
        assert s.to_frd([1.0, 2.0]).name == "half"
        assert s.to_frd([1.0, 2.0], name="other").name == "other"
        assert isinstance(s.with_name(None).to_frd([1.0]).name, str)

    def test_to_frd_scalar_and_eval(self):
        s = cs.ZV(1.0)
        frd = s.to_frd(2.0)
        np.testing.assert_array_equal(frd.omega, [2.0])
        np.testing.assert_allclose(frd.eval(2.0), s(2j), rtol=1e-14)

    @pytest.mark.parametrize("omega", [0.0, -1.0, [1.0, np.nan],
                                       [1.0, np.inf], [0.0, 1.0]])
    def test_to_frd_bad_omega(self, omega):
        with pytest.raises(ValueError, match="omega must be finite and > 0"):
            Shaper([1.0], [0.0]).to_frd(omega)

    # -- to_tf ---------------------------------------------------------------
    def test_to_tf_example(self):
        H = Shaper([0.5, 0.5], [0.0, 0.3], name="h").to_tf(0.1)
        assert isinstance(H, ct.TransferFunction)
        assert H.dt == 0.1 and H.ninputs == 1 and H.noutputs == 1
        assert H.name == "h"
        num = np.ravel(H.num[0][0])
        den = np.ravel(H.den[0][0])
        # (0.5 z^3 + 0.5) / z^3: poles all at z = 0 (FIR).
        np.testing.assert_allclose(num / den[0], [0.5, 0.0, 0.0, 0.5])
        np.testing.assert_allclose(den / den[0], [1.0, 0.0, 0.0, 0.0])
        np.testing.assert_allclose(H.poles(), 0.0, atol=1e-12)
        np.testing.assert_allclose(H.dcgain(), 1.0)

    def test_to_tf_name_and_static(self):
        s = Shaper([2.0], [0.0])
        H = s.to_tf(0.5, name="gain")
        assert H.name == "gain" and H.dt == 0.5
        np.testing.assert_allclose(H(np.exp(0.3j)), 2.0)

    def test_to_tf_delayed_start(self):
        H = Shaper([1.0], [0.3]).to_tf(0.1)
        z = np.exp(0.7 + 0.4j)
        np.testing.assert_allclose(H(z), z ** -3, rtol=1e-12)

    @pytest.mark.filterwarnings("ignore:underflow:RuntimeWarning")
    @given(shapers(), st.floats(-0.5, 0.5), st.floats(-np.pi / DT,
                                                      np.pi / DT))
    def test_to_tf_matches_shaper(self, s, sigma, omega):
        H = s.to_tf(DT)
        assert H.dt == DT
        sv = complex(sigma, omega)
        np.testing.assert_allclose(H(np.exp(sv * DT)), s(sv), rtol=1e-9,
                                   atol=1e-11 * (_bound(s, sv) + 1))

    @pytest.mark.filterwarnings(
        "ignore::scipy.signal._filter_design.BadCoefficients")
    @given(shapers(), st.integers(0, 2 ** 31 - 1))
    def test_to_tf_forced_response_equals_shape(self, s, seed):
        n = 100
        timepts = np.arange(n) * DT
        inputs = np.random.default_rng(seed).normal(size=n)
        H = s.to_tf(DT)
        response = ct.forced_response(H, timepts, inputs)
        shaped = s.shape(timepts, inputs)
        np.testing.assert_allclose(response.outputs, shaped, rtol=1e-9,
                                   atol=1e-11 * _scale(s))

    def test_to_tf_off_grid_raises(self):
        s = Shaper([0.5, 0.5], [0.0, 0.35])
        with pytest.raises(ValueError, match="not multiples of dt=0.1"):
            s.to_tf(0.1)
        with pytest.raises(ValueError, match="rounding='nearest'"):
            s.to_tf(0.1)

    def test_to_tf_on_grid_within_float_rounding(self):
        # 0.3 / 0.1 = 2.9999999999999996: on the grid.
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            Shaper([0.5, 0.5], [0.0, 0.3]).to_tf(0.1)
            Shaper([0.5, 0.5], [0.0, 0.3]).to_tf(0.1, rounding="nearest")

    def test_to_tf_rounding_nearest(self):
        s = Shaper([0.5, 0.25, 0.25], [0.0, 0.34, 0.58])
        with pytest.warns(cs.RoundingWarning,
                          match=r"2 impulse time\(s\) rounded to the nearest "
                                r"multiple of dt=0.1") as record:
            H = s.to_tf(0.1, rounding="nearest")
        assert record[0].filename == __file__  # stacklevel points here
        rounded = Shaper([0.5, 0.25, 0.25], [0.0, 0.3, 0.6]).to_tf(0.1)
        z = np.exp(0.2 + 1.1j)
        np.testing.assert_allclose(H(z), rounded(z), rtol=1e-12)
        assert issubclass(cs.RoundingWarning, UserWarning)

    def test_to_tf_rounding_merges_samples(self):
        s = Shaper([0.5, 0.5], [0.0, 0.04])
        with pytest.warns(cs.RoundingWarning, match="1 impulse time"):
            H = s.to_tf(0.1, rounding="nearest")
        np.testing.assert_allclose(H(np.exp(0.5j)), 1.0)

    @pytest.mark.parametrize("rounding", ["floor", "Nearest", 1, True])
    def test_to_tf_bad_rounding(self, rounding):
        s = Shaper([0.5, 0.5], [0.0, 0.3])
        with pytest.raises(ValueError, match="rounding must be None or "
                                             "'nearest'"):
            s.to_tf(0.1, rounding=rounding)

    @pytest.mark.parametrize("dt, exc, match", [
        (0.0, ValueError, "dt must be > 0"),
        (-0.1, ValueError, "dt must be > 0"),
        (np.nan, ValueError, "dt must be finite"),
        (np.inf, ValueError, "dt must be finite"),
        ([0.1, 0.2], TypeError, "dt must be a real number"),
        (np.array([0.1, 0.2]), ValueError, "dt must be a scalar"),
        ("0.1", TypeError, "dt must be a real number"),
        (True, TypeError, "dt must be a real number"),
    ])
    def test_to_tf_bad_dt(self, dt, exc, match):
        with pytest.raises(exc, match=match):
            Shaper([0.5, 0.5], [0.0, 0.3]).to_tf(dt)


# -- time domain ------------------------------------------------------------

class TestShape:

    def test_example(self):
        t = np.arange(5) * 0.5
        np.testing.assert_array_equal(
            Shaper([0.5, 0.5], [0.0, 1.0]).shape(t, 1.0),
            [0.5, 0.5, 1.0, 1.0, 1.0])

    def test_default_input_is_a_step(self):
        t = np.arange(6) * 0.5
        s = Shaper([0.2, 0.8], [0.5, 1.5])
        np.testing.assert_array_equal(s.shape(t), s.shape(t, np.ones(6)))
        np.testing.assert_allclose(s.shape(t), [0, 0.2, 0.2, 1, 1, 1])
        np.testing.assert_allclose(s.shape(t, 2.0), 2 * s.shape(t))

    def test_independent_of_start_time(self):
        s = Shaper([0.2, 0.8], [0.5, 1.25])
        u = np.sin(np.arange(40) * 0.3)
        np.testing.assert_allclose(s.shape(5.0 + np.arange(40) * 0.25, u),
                                   s.shape(np.arange(40) * 0.25, u),
                                   rtol=1e-12, atol=1e-14)

    def test_impulse_beyond_the_grid(self):
        s = Shaper([0.5, 0.5], [0.0, 100.0])
        t = np.arange(10) * 0.5
        np.testing.assert_array_equal(s.shape(t, 1.0), 0.5 * np.ones(10))

    @given(shapers(), st.integers(0, 2 ** 31 - 1))
    def test_on_grid_is_exact_delay(self, s, seed):
        n = 90
        timepts = np.arange(n) * DT
        u = np.random.default_rng(seed).normal(size=n)
        expected = np.zeros(n)
        for amp, t in s:
            k = int(round(t / DT))
            expected[k:] += amp * u[:n - k]
        np.testing.assert_allclose(s.shape(timepts, u), expected,
                                   rtol=1e-12, atol=1e-13 * _scale(s))

    @given(shapers(times=CONTINUOUS_TIMES),
           st.sampled_from([0.1, 0.25, 0.3]), st.floats(0.1, 3.0))
    def test_off_grid_ramp_is_exact(self, s, dt, slope):
        # Linear interpolation reproduces a ramp from rest exactly.
        timepts = np.arange(int(14 / dt)) * dt
        ramp = slope * timepts
        expected = sum(amp * slope * np.maximum(timepts - t, 0.0)
                       for amp, t in s)
        np.testing.assert_allclose(s.shape(timepts, ramp), expected,
                                   rtol=1e-9, atol=1e-9 * _scale(s))

    @given(shapers(times=CONTINUOUS_TIMES))
    def test_off_grid_delayed_ramp_is_exact(self, s):
        dt = 0.2
        timepts = np.arange(80) * dt
        start = 10 * dt  # the kink on the grid
        ramp = np.maximum(timepts - start, 0.0)
        expected = sum(amp * np.maximum(timepts - start - t, 0.0)
                       for amp, t in s)
        np.testing.assert_allclose(s.shape(timepts, ramp), expected,
                                   rtol=1e-9, atol=1e-9 * _scale(s))

    def test_off_grid_interpolates_linearly(self):
        t = np.arange(6) * 1.0
        u = np.array([0.0, 1.0, 4.0, 9.0, 16.0, 25.0])
        y = Shaper([1.0], [1.25]).shape(t, u)
        # y(k) = u(k - 1.25), linear between samples, 0 before the start.
        np.testing.assert_allclose(y, [0, 0, 0.75, 3.25, 7.75, 14.25])

    def test_off_grid_step_is_the_sampled_staircase(self):
        np.testing.assert_allclose(
            Shaper([1.0], [0.5]).shape([0.0, 1.0, 2.0, 3.0], 1.0),
            [0.0, 1.0, 1.0, 1.0])

    def test_multichannel(self):
        s = Shaper([0.3, -0.2, 0.9], [0.0, 0.35, 1.0])
        t = np.arange(30) * 0.1
        rng = np.random.default_rng(0)
        u = rng.normal(size=(3, 30))
        y = s.shape(t, u)
        assert y.shape == (3, 30)
        for row in range(3):
            np.testing.assert_allclose(y[row], s.shape(t, u[row]),
                                       rtol=1e-14, atol=1e-15)
        u3 = rng.normal(size=(2, 4, 30))
        y3 = s.shape(t, u3)
        assert y3.shape == (2, 4, 30)
        np.testing.assert_allclose(y3[1, 2], s.shape(t, u3[1, 2]),
                                   rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(s.shape(t, u.tolist()), y)

    def test_linear_in_inputs(self):
        s = Shaper([0.3, 0.7], [0.0, 0.45])
        t = np.arange(20) * 0.1
        rng = np.random.default_rng(1)
        u, v = rng.normal(size=(2, 20))
        np.testing.assert_allclose(s.shape(t, 2 * u - 3 * v),
                                   2 * s.shape(t, u) - 3 * s.shape(t, v),
                                   rtol=1e-12, atol=1e-13)

    @given(shapers(), shapers(times=CONTINUOUS_TIMES))
    def test_cascade_composes_on_grid(self, a, b):
        # `a` on the grid turns a ramp into ramps with kinks on the grid,
        # which `b` (off the grid) shapes exactly: shaping twice equals
        # shaping once with the cascade.
        timepts = np.arange(150) * DT
        ramp = timepts.copy()
        twice = b.shape(timepts, a.shape(timepts, ramp))
        np.testing.assert_allclose((a * b).shape(timepts, ramp), twice,
                                   rtol=1e-9,
                                   atol=1e-9 * _scale(a) * _scale(b))

    def test_does_not_modify_inputs(self):
        u = np.linspace(0, 1, 10)
        u_copy = u.copy()
        Shaper([0.5, 0.5], [0.0, 0.35]).shape(np.arange(10) * 0.1, u)
        np.testing.assert_array_equal(u, u_copy)

    @pytest.mark.parametrize("timepts", [
        [0.0], [], np.zeros((2, 3)), 1.0])
    def test_bad_timepts_shape(self, timepts):
        with pytest.raises(ValueError, match="timepts must be a 1-D array of "
                                             ">= 2 points"):
            Shaper([1.0], [0.0]).shape(timepts)

    @pytest.mark.parametrize("timepts", [
        [0.0, 0.1, 0.3], [0.0, -0.1, -0.2], [0.0, 0.0, 0.0],
        [0.0, np.nan, 0.2], [0.0, 1.0, 2.0, 3.0 + 1e-6]])
    def test_nonuniform_timepts(self, timepts):
        with pytest.raises(ValueError, match="timepts must be uniformly "
                                             "spaced and increasing"):
            Shaper([1.0], [0.0]).shape(timepts)

    def test_uniform_grid_far_from_zero(self):
        timepts = 1e4 + np.arange(1000) * 1e-3
        y = Shaper([0.5, 0.5], [0.0, 0.1]).shape(timepts, 1.0)
        np.testing.assert_allclose(y[[0, 50, 150, -1]], [0.5, 0.5, 1.0, 1.0])

    @pytest.mark.parametrize("inputs, match", [
        (np.ones(3), "inputs has 3 samples along its last axis, timepts "
                     "has 4"),
        (np.ones(5), "inputs has 5 samples"),
        (np.ones((4, 2)), "inputs has 2 samples"),
        ([[1.0, 2.0, 3.0]], "inputs has 3 samples"),
    ])
    def test_wrong_inputs_length(self, inputs, match):
        with pytest.raises(ct.ControlDimension, match=match):
            Shaper([1.0], [0.0]).shape(np.arange(4) * 0.5, inputs)


# -- residual vibration ---------------------------------------------------------

class TestResidualVibration:

    def test_zv_zero_at_design(self):
        for wn, zeta in [(1.0, 0.0), (2.5, 0.1), (10.0, 0.7)]:
            zv = cs.ZV(wn, zeta)
            np.testing.assert_allclose(zv.residual_vibration(wn, zeta), 0.0,
                                       atol=1e-14)

    def test_undamped_zv_closed_form(self):
        wn = 3.0
        w = np.linspace(0.1, 20, 200)
        np.testing.assert_allclose(cs.ZV(wn).residual_vibration(w),
                                   np.abs(np.cos(np.pi * w / (2 * wn))),
                                   rtol=1e-12, atol=1e-14)

    def test_single_impulse(self):
        s = Shaper([1.0], [0.0])
        np.testing.assert_allclose(s.residual_vibration([0.5, 1.0, 30.0],
                                                        [0.0, 0.5, 0.9]), 1.0)
        # A lone delayed impulse: V = |A| whatever the delay and damping.
        np.testing.assert_allclose(
            Shaper([-0.5], [3.0]).residual_vibration(2.0, 0.3), 0.5)

    def test_scalar_return(self):
        v = cs.ZV(1.0).residual_vibration(2.0)
        assert isinstance(v, float) and np.ndim(v) == 0

    def test_broadcasting(self):
        s = Shaper([0.3, 0.5, 0.2], [0.0, 1.1, 2.3])
        wn = np.array([0.5, 1.0, 2.0])[:, None]
        zeta = np.array([0.0, 0.1, 0.3, 0.6])
        v = s.residual_vibration(wn, zeta)
        assert v.shape == (3, 4)
        for i in range(3):
            for j in range(4):
                np.testing.assert_allclose(
                    v[i, j], s.residual_vibration(wn[i, 0], zeta[j]),
                    rtol=1e-14)
        assert s.residual_vibration([1.0, 2.0]).shape == (2,)
        assert s.residual_vibration(1.0, [0.0, 0.1]).shape == (2,)
        assert s.residual_vibration([[1.0]]).shape == (1, 1)

    def test_broadcast_mismatch(self):
        with pytest.raises(ValueError):
            cs.ZV(1.0).residual_vibration([1.0, 2.0], [0.0, 0.1, 0.2])

    def test_literal_formula(self):
        s = Shaper([0.4, -0.3, 0.9], [0.0, 0.8, 2.1])
        wn, zeta = 1.7, 0.15
        sigma, wd = zeta * wn, wn * np.sqrt(1 - zeta ** 2)
        c = sum(a * np.exp(sigma * t) * np.cos(wd * t) for a, t in s)
        sn = sum(a * np.exp(sigma * t) * np.sin(wd * t) for a, t in s)
        expected = np.exp(-sigma * s.duration) * np.sqrt(c ** 2 + sn ** 2)
        np.testing.assert_allclose(s.residual_vibration(wn, zeta), expected,
                                   rtol=1e-13)

    def test_no_overflow_heavy_damping(self):
        s = Shaper([0.5, 0.5], [0.0, 500.0])
        v = s.residual_vibration(100.0, 0.9)
        assert np.isfinite(v)
        np.testing.assert_allclose(v, 0.5, rtol=1e-12)

    @given(shapers(times=CONTINUOUS_TIMES), WN, ZETA)
    def test_matches_free_response(self, s, wn, zeta):
        np.testing.assert_allclose(s.residual_vibration(wn, zeta),
                                   _free_vibration_ratio(s, wn, zeta),
                                   rtol=1e-8, atol=1e-10 * _scale(s))

    @pytest.mark.parametrize("shaper", [
        Shaper([0.4, -0.3, 0.9], [0.0, 0.8, 2.1]),
        Shaper([1.0, 2.0], [0.5, 3.7]),
        cs.ZVD(1.0, 0.2),
    ])
    @pytest.mark.parametrize("wn, zeta", [(0.7, 0.0), (1.3, 0.1),
                                          (4.0, 0.5)])
    def test_matches_state_space_simulation(self, shaper, wn, zeta):
        np.testing.assert_allclose(
            shaper.residual_vibration(wn, zeta),
            _state_space_vibration_ratio(shaper, wn, zeta), rtol=1e-9,
            atol=1e-12)

    @given(shapers(times=CONTINUOUS_TIMES), shapers(times=CONTINUOUS_TIMES),
           WN, ZETA)
    def test_cascade_multiplies(self, a, b, wn, zeta):
        # V = exp(-sigma T_n) |H(-sigma - j wd)| and T_n(a*b) = T_n(a) +
        # T_n(b) (times >= 0): V is multiplicative for every zeta.
        np.testing.assert_allclose(
            (a * b).residual_vibration(wn, zeta),
            a.residual_vibration(wn, zeta) * b.residual_vibration(wn, zeta),
            rtol=1e-9, atol=1e-9 * _scale(a) * _scale(b))

    @given(shapers(times=CONTINUOUS_TIMES), WN, ZETA)
    def test_equals_scaled_transfer_function_magnitude(self, s, wn, zeta):
        sigma, wd = zeta * wn, wn * np.sqrt(1 - zeta ** 2)
        expected = np.exp(-sigma * s.duration) * abs(s(complex(-sigma, -wd)))
        np.testing.assert_allclose(s.residual_vibration(wn, zeta), expected,
                                   rtol=1e-9, atol=1e-11 * _scale(s))

    @given(shapers(times=CONTINUOUS_TIMES), WN,
           st.floats(-3, 3, allow_nan=False))
    def test_scales_with_amplitude(self, s, wn, c):
        np.testing.assert_allclose((c * s).residual_vibration(wn, 0.1),
                                   abs(c) * s.residual_vibration(wn, 0.1),
                                   rtol=1e-12, atol=1e-14 * _scale(s))

    def test_frequency_in_rad_per_s(self):
        zv = cs.ZV.from_hz(1.5, 0.1)
        assert zv == cs.ZV(2 * np.pi * 1.5, 0.1)
        np.testing.assert_allclose(
            zv.residual_vibration(2 * np.pi * 1.5, 0.1), 0.0, atol=1e-14)
        with pytest.raises(TypeError, match="Hz"):
            zv.residual_vibration(1.5, 0.1, Hz=True)

    @pytest.mark.parametrize("wn", [0.0, -1.0, np.nan, np.inf,
                                    [1.0, 0.0], [[1.0, -2.0]]])
    def test_bad_wn(self, wn):
        with pytest.raises(ValueError, match="wn must be finite and > 0"):
            cs.ZV(1.0).residual_vibration(wn)

    @pytest.mark.parametrize("zeta", [-0.1, 1.0, 1.5, np.nan, np.inf,
                                      [0.0, 1.0]])
    def test_bad_zeta(self, zeta):
        with pytest.raises(ValueError, match=r"zeta must be in \[0, 1\)"):
            cs.ZV(1.0).residual_vibration(1.0, zeta)

    def test_non_numeric_wn_named(self):
        with pytest.raises((TypeError, ValueError), match="wn"):
            cs.ZV(1.0).residual_vibration("abc")


# -- insensitivity --------------------------------------------------------------

class TestInsensitivity:

    @pytest.mark.parametrize("wn", [0.5, 1.0, 7.3])
    @pytest.mark.parametrize("vtol", [0.01, 0.05, 0.1, 0.3])
    def test_zv_undamped_analytic(self, wn, vtol):
        # V = |cos(pi w / (2 wn))|: band wn (1 -+ 2 asin(vtol) / pi).
        low, high = cs.ZV(wn).insensitivity(wn, vtol=vtol)
        half = 2 * np.arcsin(vtol) / np.pi
        np.testing.assert_allclose(low, wn * (1 - half), rtol=1e-6)
        np.testing.assert_allclose(high, wn * (1 + half), rtol=1e-6)
        np.testing.assert_allclose(high - low, 4 * np.arcsin(vtol) / np.pi
                                   * wn, rtol=1e-6)

    def test_default_vtol_and_zeta(self):
        low, high = cs.ZV(1.0).insensitivity(1.0)
        assert high - low == pytest.approx(4 * np.arcsin(0.05) / np.pi,
                                           rel=1e-6)
        assert (low, high) == cs.ZV(1.0).insensitivity(1.0, 0.0, vtol=0.05)

    @pytest.mark.parametrize("vtol", [0.02, 0.05, 0.2])
    def test_zvd_undamped_analytic(self, vtol):
        # Symmetric, V = cos^2(pi w / (2 wn)): band edges at cos^2 = vtol.
        wn = 2.0
        low, high = cs.ZVD(wn).insensitivity(wn, vtol=vtol)
        half = 2 * np.arcsin(np.sqrt(vtol)) / np.pi
        np.testing.assert_allclose([low, high],
                                   [wn * (1 - half), wn * (1 + half)],
                                   rtol=1e-6)

    @pytest.mark.parametrize("vtol", [0.01, 0.05, 0.15])
    def test_symmetric_three_impulse_analytic(self, vtol):
        # [a, 1 - 2a, a] at [0, T, 2T]: V(w) = |1 - 2a + 2a cos(w T)|,
        # zero at wn for cos(wn T) = -(1 - 2a) / (2a); the band is not
        # symmetric about wn.
        a, wn = 0.3, 1.5
        period = np.arccos(-(1 - 2 * a) / (2 * a)) / wn
        s = Shaper([a, 1 - 2 * a, a], [0.0, period, 2 * period])
        np.testing.assert_allclose(s.residual_vibration(wn), 0.0, atol=1e-14)
        low, high = s.insensitivity(wn, vtol=vtol)
        expected_low = np.arccos((vtol - (1 - 2 * a)) / (2 * a)) / period
        expected_high = np.arccos((-vtol - (1 - 2 * a)) / (2 * a)) / period
        np.testing.assert_allclose([low, high], [expected_low, expected_high],
                                   rtol=1e-6)
        assert high - wn > wn - low

    @pytest.mark.parametrize("shaper, zeta", [
        (cs.ZV(1.0, 0.1), 0.1), (cs.ZVD(3.0, 0.2), 0.2),
        (cs.ZV(1.0), 0.02)])
    def test_damped_band_edges(self, shaper, zeta):
        wn, vtol = shaper.wn, 0.05
        assert shaper.residual_vibration(wn, zeta) <= vtol
        low, high = shaper.insensitivity(wn, zeta, vtol=vtol)
        assert low < wn < high
        np.testing.assert_allclose(
            shaper.residual_vibration([low, high], zeta), vtol, rtol=1e-6)
        inside = np.linspace(low, high, 2001)[1:-1]
        assert np.all(shaper.residual_vibration(inside, zeta)
                      <= vtol * (1 + 1e-6))
        assert np.all(shaper.residual_vibration(
            [low * (1 - 1e-4), high * (1 + 1e-4)], zeta) > vtol)

    def test_always_below_tolerance(self):
        # V = 0.01 at every frequency: no edge below 1e-3 wn or above 100 wn.
        assert Shaper([0.01], [0.0]).insensitivity(1.0) == (0.0, np.inf)

    def test_band_in_rad_per_s(self):
        zv = cs.ZV.from_hz(0.8)
        low, high = zv.insensitivity(2 * np.pi * 0.8)
        half = 2 * np.arcsin(0.05) / np.pi
        np.testing.assert_allclose(
            [low, high], 2 * np.pi * 0.8 * np.array([1 - half, 1 + half]),
            rtol=1e-6)
        with pytest.raises(TypeError, match="Hz"):
            zv.insensitivity(0.8, Hz=True)

    def test_vibration_above_tolerance(self):
        with pytest.raises(ValueError, match=r"residual vibration at wn=1 "
                                             r"rad/s is 1 > vtol=0.05"):
            Shaper([1.0], [0.0]).insensitivity(1.0)
        with pytest.raises(ValueError, match="> vtol=0.01"):
            cs.ZV(1.0).insensitivity(1.1, vtol=0.01)

    @pytest.mark.parametrize("wn, exc, match", [
        (0.0, ValueError, "wn must be > 0"),
        (-1.0, ValueError, "wn must be > 0"),
        (np.nan, ValueError, "wn must be finite"),
        (np.inf, ValueError, "wn must be finite"),
        (np.array([1.0, 2.0]), ValueError, "wn must be a scalar"),
        ("1.0", TypeError, "wn must be a real number"),
        (True, TypeError, "wn must be a real number"),
        ([1.0], TypeError, "wn must be a real number"),
    ])
    def test_bad_wn(self, wn, exc, match):
        with pytest.raises(exc, match=match):
            cs.ZV(1.0).insensitivity(wn)

    @pytest.mark.parametrize("zeta, exc, match", [
        (-0.1, ValueError, r"zeta must be in \[0, 1\)"),
        (1.0, ValueError, r"zeta must be in \[0, 1\)"),
        (np.nan, ValueError, "zeta must be finite"),
        (np.array([0.0, 0.1]), ValueError, "zeta must be a scalar"),
        (None, TypeError, "zeta must be a real number"),
    ])
    def test_bad_zeta(self, zeta, exc, match):
        with pytest.raises(exc, match=match):
            cs.ZV(1.0).insensitivity(1.0, zeta)

    @pytest.mark.parametrize("vtol, exc, match", [
        (0.0, ValueError, r"vtol must be in \(0, 1\)"),
        (1.0, ValueError, r"vtol must be in \(0, 1\)"),
        (-0.05, ValueError, r"vtol must be in \(0, 1\)"),
        (np.nan, ValueError, "vtol must be finite"),
        ("5%", TypeError, "vtol must be a real number"),
    ])
    def test_bad_vtol(self, vtol, exc, match):
        with pytest.raises(exc, match=match):
            cs.ZV(1.0).insensitivity(1.0, vtol=vtol)
