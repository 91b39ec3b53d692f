"""Harness of the fuzz tests: call, classify, check.

Every fuzzed call goes through :func:`call`.  It runs the call with
``RuntimeWarning`` turned into an error and returns an :class:`Outcome`:
either the call returned (the test then checks the returned value against
the function's documented law, computed independently with numpy), or it
raised one of the allowed exceptions and the message names one of the
arguments given in ``names``.  Anything else -- a numpy/scipy internal
exception (``LinAlgError``, ``IndexError``, ``ZeroDivisionError``,
``AttributeError``, ``KeyError``, a broadcast error, ...) or an allowed
type raised from inside numpy/scipy rather than by control_shapers or
python-control -- fails the test.
"""

import math
import os
import warnings

import control as ct
import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

import control_shapers as cs

__all__ = ["ALLOWED", "Outcome", "call", "fuzz_settings", "bad_scalars",
           "scalars", "bad_vectors", "vibration", "frd_closed_form",
           "assert_finite", "any_kind"]

# The exceptions a public entry point may raise on bad input.
ALLOWED = (ValueError, TypeError, ct.ControlArgument, ct.ControlDimension,
           ct.ControlMIMONotImplemented)

# Where an allowed exception may originate (innermost traceback frame):
# our package, python-control, or a frame of the test itself (a builder).
_PACKAGE_DIR = os.path.dirname(cs.__file__)
_CONTROL_DIR = os.path.dirname(ct.__file__)
_TESTS_DIR = os.path.dirname(os.path.abspath(__file__))

# Messages of numpy/Python internals that are never an argument check,
# even when they happen to mention an argument's name.
_INTERNAL = ("could not be broadcast", "zero-size array", "negative dimensions",
             "object is not iterable", "not subscriptable", "has no attribute",
             "could not convert string", "setting an array element",
             "unsupported operand", "Singular matrix", "invalid literal",
             "truth value of an array", "only length-1 arrays",
             "only integer scalar arrays", "unhashable type")


def fuzz_settings(max_examples=25, **kwargs):
    """Deterministic, deadline-free hypothesis settings for the fuzz tests."""
    return settings(derandomize=True, deadline=None, max_examples=max_examples,
                    database=None,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.filter_too_much,
                                           HealthCheck.data_too_large],
                    **kwargs)


class Outcome:
    """The result of one fuzzed call: ``ok`` with ``value``, or ``error``."""

    def __init__(self, value=None, error=None, caught=()):
        self.ok = error is None
        self.value = value
        self.error = error
        self.warnings = [w.category for w in caught]

    def __repr__(self):
        return (f"Outcome(ok, {self.value!r})" if self.ok
                else f"Outcome(error, {self.error!r})")


def _origin(exc):
    """Filename of the innermost Python frame that raised `exc`."""
    tb = exc.__traceback__
    filename = None
    while tb is not None:
        filename = tb.tb_frame.f_code.co_filename
        tb = tb.tb_next
    return filename or ""


def check_error(exc, names):
    """Assert that `exc` is a clear argument error naming one of `names`."""
    text = str(exc)
    assert not isinstance(exc, np.linalg.LinAlgError), (
        f"internal LinAlgError escaped: {exc!r}")
    for internal in _INTERNAL:
        assert internal not in text, f"internal error escaped: {exc!r}"
    origin = os.path.abspath(_origin(exc))
    assert origin.startswith((_PACKAGE_DIR, _CONTROL_DIR, _TESTS_DIR)), (
        f"{type(exc).__name__} raised inside {origin}, not by an argument "
        f"check: {exc!r}")
    if isinstance(names, str):
        names = (names,)
    assert any(name in text for name in names), (
        f"message does not name any of {names}: {exc!r}")


def call(function, *args, names, **kwargs):
    """Call ``function(*args, **kwargs)`` and classify what happened.

    ``names`` are the argument names (or a small set of synonyms) one of
    which an error message must contain.  Returns an :class:`Outcome`;
    any exception that is not an allowed argument error propagates (or
    fails an assertion), and so does a ``RuntimeWarning``.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warnings.simplefilter("error", RuntimeWarning)
        try:
            value = function(*args, **kwargs)
        except ALLOWED as exc:
            check_error(exc, names)
            return Outcome(error=exc, caught=caught)
    return Outcome(value=value, caught=caught)


# -- strategies of bad and edge inputs ---------------------------------------
SPECIAL_FLOATS = [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300,
                  -1e-300, 0.0, -0.0, -1.0, 1e-12, 1e12, 5e-324]
WRONG_TYPES = ["1", "abc", None, True, False, 1 + 1j, np.complex128(1),
               [[1.0]], [1.0, 2.0], [], np.array([]), np.array([[1.0]]),
               {"a": 1}, object(), np.nan * np.ones(2)]


def bad_scalars():
    """Scalars that are edge or wrong: specials, wrong types, any float."""
    return st.one_of(
        st.sampled_from(SPECIAL_FLOATS),
        st.sampled_from(WRONG_TYPES),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-5, 5),
        st.sampled_from([np.float32(1.5), np.int64(3), np.float64(2.0)]),
    )


def scalars(low, high):
    """Either a valid float in [low, high] or a bad/edge scalar."""
    return st.one_of(st.floats(low, high), bad_scalars())


def bad_vectors(size=3):
    """Vectors: good, with specials, empty, 2-D, wrong types, wrong lengths."""
    good = st.lists(st.floats(0, 10), min_size=1, max_size=size + 2)
    special = st.lists(st.sampled_from(SPECIAL_FLOATS), min_size=1,
                       max_size=size)
    return st.one_of(
        good, special,
        st.just([]), st.just(np.zeros(0)), st.just([[1.0, 2.0], [3.0, 4.0]]),
        st.just(["a", "b"]), st.just([None, 1.0]), st.just([1 + 1j, 2.0]),
        st.just([True, 1.0]), st.just("123"), st.just(None), st.just(5.0),
        st.just([[1.0], [2.0, 3.0]]))


def any_kind():
    """Anything at all: a scalar, a vector or a wrong type."""
    return st.one_of(bad_scalars(), bad_vectors())


# -- independent laws ----------------------------------------------------------
def vibration(amplitudes, times, wn, zeta=0.0):
    """Residual vibration of an impulse sequence, written out (Singh-Seering).

    ``V = |sum A_i exp(zeta wn t_i) exp(j wd t_i)| exp(-zeta wn t_n)``,
    evaluated with the decay relative to the last impulse so that it does
    not overflow; normalised by the DC gain ``|sum A_i|`` as the families
    (which sum to 1) have it.
    """
    a = np.asarray(amplitudes, dtype=float)
    t = np.asarray(times, dtype=float)
    wd = wn * math.sqrt(1.0 - zeta ** 2)
    phasor = np.sum(a * np.exp(zeta * wn * (t - t[-1])) * np.exp(1j * wd * t))
    return abs(phasor)


def frd_closed_form(amplitudes, times, omega):
    """``sum_i A_i exp(-j w t_i)`` for each frequency of `omega`."""
    a = np.asarray(amplitudes, dtype=float)
    t = np.asarray(times, dtype=float)
    w = np.asarray(omega, dtype=float).reshape(-1)
    return np.exp(-1j * np.outer(w, t)) @ a


def assert_finite(*values):
    """Every value (scalar or array) is finite."""
    for value in values:
        arr = np.asarray(value)
        assert np.all(np.isfinite(arr)), f"non-finite result {value!r}"


def exotic(value):
    """True for a value whose elements are not plain reals (str, complex,
    bool, None, objects), or that is ragged or empty: the inputs whose
    conversion to a float array fails inside numpy unless checked first."""
    if value is None:
        return False
    try:
        arr = np.asarray(value)
    except ValueError:
        return True
    if arr.size == 0:
        return True
    if arr.dtype.kind in "iuf":
        return False
    if arr.dtype.kind == "O":
        return any(not isinstance(v, (int, float, np.integer, np.floating))
                   or isinstance(v, (bool, np.bool_)) for v in arr.ravel())
    return True
