"""Argument checks shared by the modules (one wording for every error)."""

import inspect
import numbers

import control as ct
import numpy as np


def check_kwargs(kwargs, target=None):
    """Raise the python-control error for unknown keywords.

    Without `target`, every keyword in `kwargs` is unknown; with it, those
    that the callable `target` (to which they are forwarded) does not take
    by keyword.
    """
    unknown = set(kwargs)
    if target is not None:
        try:
            params = inspect.signature(target).parameters.values()
        except (TypeError, ValueError):  # not introspectable: the call decides
            return
        if any(p.kind is p.VAR_KEYWORD for p in params):
            return
        unknown -= {p.name for p in params
                    if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    if unknown:
        raise TypeError("unrecognized keyword(s): " + ", ".join(sorted(unknown)))


def real_scalar(value, name):
    """Return `value` as a finite float, else raise naming `name`."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (numbers.Real, np.ndarray)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    try:
        value = np.asarray(value, dtype=float)
    except OverflowError:
        # An int beyond the float range (2**1100): not a finite number.
        raise ValueError(f"{name} must be finite, got an integer beyond "
                         "the float range") from None
    if value.ndim != 0:
        raise ValueError(f"{name} must be a scalar, got shape {value.shape}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def boolean(value, name):
    """`value` as a bool if it is True or False, else raise naming `name`
    (a string such as "no" is not False)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def positive(value, name):
    """A finite float > 0."""
    value = real_scalar(value, name)
    if value <= 0:
        raise ValueError(f"{name} must be > 0, got {value}")
    return value


def nonnegative(value, name):
    """A finite float >= 0."""
    value = real_scalar(value, name)
    if value < 0:
        raise ValueError(f"{name} must be >= 0, got {value}")
    return value


def natural_frequency(wn, *, name="wn"):
    """An undamped natural frequency in rad/s: a finite float > 0."""
    return positive(wn, name)


def damping_ratio(zeta, name="zeta", upper=1.0):
    """A damping ratio in [0, upper)."""
    zeta = real_scalar(zeta, name)
    if not 0 <= zeta < upper:
        raise ValueError(f"{name} must be in [0, {upper:g}), got {zeta}")
    return zeta


# Smallest tolerance the shortest-filter designs (SI, tolerance_design,
# si_from_modes) accept: below 0.1 % a positive filter over a band needs
# ever more impulses (15 for 1e-6 on a +-20 % band, minutes of design),
# and the squared tolerances of the design underflow towards 1e-150.
DESIGN_VTOL_MIN = 1e-3


def tolerance(vtol, name="vtol", *, design=False):
    """A residual-vibration tolerance in (0, 1); in [DESIGN_VTOL_MIN, 1)
    for a shortest-filter design (`design` True)."""
    vtol = real_scalar(vtol, name)
    if design and not DESIGN_VTOL_MIN <= vtol < 1:
        raise ValueError(f"{name} must be in [{DESIGN_VTOL_MIN:g}, 1) for a "
                         f"shortest-filter design, got {vtol}")
    if not 0 < vtol < 1:
        raise ValueError(f"{name} must be in (0, 1), got {vtol}")
    return vtol


def count(value, name, minimum=1):
    """An integer >= `minimum`."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def channel(index, labels, name):
    """Index of a signal given by position or by one of its `labels`."""
    if isinstance(index, str):
        if index not in labels:
            raise ValueError(f"{name} {index!r} not in {list(labels)}")
        return list(labels).index(index)
    index = count(index, name, minimum=0)
    if index >= len(labels):
        raise ValueError(
            f"{name} must be < {len(labels)} (number of {name}s), got {index}")
    return index


def real_array(value, name, *, finite=False):
    """`value` as a float array of real numbers, else raise naming `name`.

    Strings, complex numbers, objects and booleans (numpy would read
    ``"1"`` or ``True`` as a number) raise ``TypeError``; a ragged nested
    sequence raises ``ValueError``, and so do NaN and inf if `finite`.
    Any shape is accepted: the callers check their own.
    """
    try:
        arr = np.asarray(value)
    except ValueError:
        # A ragged nested sequence: numpy's message names no argument.
        raise ValueError(f"{name} must be a rectangular array of real "
                         "numbers (got a ragged sequence)") from None
    # numpy reads [True, 1.0] as floats: a bool among numbers is refused
    # too (only sequences can mix them; an ndarray has one dtype).
    if arr.dtype.kind == "b" or (
            arr.dtype.kind in "iuf" and not isinstance(value, np.ndarray)
            and arr.size and any(
                isinstance(v, (bool, np.bool_))
                for v in np.asarray(value, dtype=object).reshape(-1))):
        raise TypeError(f"{name} must be real numbers, not booleans")
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be an array of real numbers, got "
                        f"dtype {arr.dtype}")
    arr = arr.astype(float)
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def frequency_array(wn, name="wn"):
    """A float array of finite frequencies > 0 (any shape)."""
    arr = real_array(wn, name)
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0")
    return arr


def frequency_vector(omega, name="omega"):
    """The frequencies a response is evaluated or plotted at: a non-empty
    1-D float array of finite values > 0 (rad/s), sorted increasing.

    A scalar is one frequency.  Unsorted values are sorted, as
    ``ct.frequency_response`` sorts them; other shapes raise
    ``ValueError`` naming `name`.
    """
    arr = np.atleast_1d(real_array(omega, name))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array of "
                         f"frequencies (rad/s), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0 (rad/s)")
    return np.sort(arr)


# Largest number of points of a generated frequency grid (omega_num): as
# many as the largest ring buffer of shapers/_export.py; numpy's own
# limit ("Maximum allowed size exceeded") names no argument.
MAX_GRID_SIZE = 2 ** 24


def grid_count(value, name="omega_num"):
    """The number of points of a frequency grid: an integer in
    [2, MAX_GRID_SIZE]."""
    value = count(value, name, minimum=2)
    if value > MAX_GRID_SIZE:
        raise ValueError(f"{name} must be <= {MAX_GRID_SIZE}, got {value}")
    return value


def damping_array(zeta, name="zeta"):
    """A float array of damping ratios in [0, 1) (any shape)."""
    arr = real_array(zeta, name)
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or np.any(arr >= 1):
        raise ValueError(f"{name} must be in [0, 1)")
    return arr


def statespace(sys, name="sys"):
    """Convert a SISO/MIMO ``StateSpace`` or SISO ``TransferFunction``."""
    if isinstance(sys, ct.StateSpace):
        return sys
    if isinstance(sys, ct.TransferFunction):
        if sys.ninputs != 1 or sys.noutputs != 1:
            raise ct.ControlMIMONotImplemented(
                f"{name}: MIMO transfer functions are not supported (their "
                "conversion needs slycot); pass a StateSpace instead")
        return ct.ss(sys)
    raise TypeError(f"{name} must be a control.StateSpace or "
                    f"control.TransferFunction, got {type(sys).__name__}")


def interval(value, name, *, positive=False, closed=False):
    """A range ``(low, high)`` of two finite floats, else raise naming `name`.

    ``low < high`` is required (``low <= high`` if `closed`), and
    ``low > 0`` if `positive`.  Returns the pair as a tuple of floats.
    Not a pair: ``ValueError``; an element not a real number:
    ``TypeError`` (named ``name[0]`` or ``name[1]``).
    """
    # "wn_range must ...", but "zeta range must ..." for a plain name.
    label = name if name.endswith("range") else f"{name} range"
    try:
        pair = tuple(value)
    except TypeError:
        raise ValueError(f"{label} must be a pair (low, high), got "
                         f"{value!r}") from None
    if len(pair) != 2:
        raise ValueError(f"{label} must be a pair (low, high), got {value!r}")
    low = real_scalar(pair[0], f"{name}[0]")
    high = real_scalar(pair[1], f"{name}[1]")
    condition = ("0 < " if positive else "") + (
        "low <= high" if closed else "low < high")
    if (positive and low <= 0) or (high < low if closed else high <= low):
        raise ValueError(f"{label} must satisfy {condition}, got "
                         f"{(low, high)}")
    return low, high


def _is_readonly(value):
    return isinstance(value, np.ndarray) and not value.flags.writeable


def readonly_state(obj):
    """``__getstate__`` of an object with read-only arrays: its ``__dict__``
    and where the read-only arrays are in it (attributes, or items of a
    tuple or list attribute), which pickling and :func:`copy.deepcopy`
    would otherwise restore writeable."""
    state = dict(obj.__dict__)
    where = []
    for key, value in obj.__dict__.items():
        if _is_readonly(value):
            where.append((key, None))
        elif isinstance(value, (tuple, list)):
            where += [(key, i) for i, item in enumerate(value)
                      if _is_readonly(item)]
    state["_readonly_arrays"] = tuple(where)
    return state


def restore_readonly_state(obj, state):
    """``__setstate__`` matching :func:`readonly_state`."""
    state = dict(state)
    for key, index in state.pop("_readonly_arrays", ()):
        value = state[key] if index is None else state[key][index]
        value.setflags(write=False)
    obj.__dict__.update(state)
