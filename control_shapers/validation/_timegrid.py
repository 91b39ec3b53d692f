"""Private helpers of :mod:`control_shapers.validation.simulate`: the default time
grid of a shaped response (its size estimated before it is built), user
grids and commands checked, and python-control's keyword aliases."""

import control as ct
import numpy as np

from .. import _validate, config
from ..exceptions import _warn

__all__ = []

# Default time horizon after the last impulse, in periods 2 pi / wn of the
# slowest mode: at least _TAIL_MIN_PERIODS, else the 2 % settling time
# 4 / (zeta wn) of the least damped mode, capped at _TAIL_MAX_PERIODS.
_TAIL_MIN_PERIODS = 5
_TAIL_MAX_PERIODS = 10
# When the impulse times share a grid, the default sample time may be made
# at most this many times finer than the default resolution to land on it.
_MAX_REFINE = 10
# Impulse times within this many samples (relative, as Shaper.to_tf) of a
# grid point are on the grid.
_GRID_RTOL = 1e-9
# Relative tolerance on the uniformity of user time grids.
_UNIFORM_RTOL = 1e-9

# Largest default time grid: beyond it (a stiff plant) shaped_response
# refuses with the estimate instead of allocating (8 bytes x samples x
# (inputs + outputs + states) and the forced response's own copies).
_MAX_DEFAULT_SAMPLES = 2_000_000
# python-control 0.10's keyword aliases of forced_response (``T``, ``U``,
# ``X0``, ``return_x``: accepted silently) and legacy names (``u``, ``x0``:
# PendingDeprecationWarning), mirrored here: {name: (aliases, legacy)}.
_ALIASES = {"timepts": (("T",), ()), "inputs": (("U",), ("u",)),
            "initial_state": (("X0",), ("x0",)),
            "return_states": (("return_x",), ())}


# -- grid helpers ------------------------------------------------------------
def _on_grid(times, dt):
    """True if every time is an integer multiple of `dt` (to _GRID_RTOL)."""
    steps = np.asarray(times) / dt
    return bool(np.all(np.abs(steps - np.rint(steps))
                       <= _GRID_RTOL * np.maximum(1.0, np.abs(steps))))


def _common_sample_time(times, dt0):
    """Largest ``dt <= dt0`` (at most _MAX_REFINE times finer) dividing all
    `times`, or None.

    Any common grid of the times divides the smallest positive time
    ``t_ref``, so the candidates ``t_ref / n`` are searched in order of
    decreasing ``dt``, starting from the first ``n`` with ``t_ref / n <=
    dt0``.
    """
    positive = times[times > 0]
    if positive.size == 0:
        return dt0
    t_ref = positive.min()
    n_min = max(1, int(np.ceil(t_ref / dt0 * (1 - 1e-12))))
    ratios = positive / t_ref
    for start in range(n_min, _MAX_REFINE * n_min + 1, 4096):
        n = np.arange(start, min(start + 4096, _MAX_REFINE * n_min + 1))
        steps = np.multiply.outer(n, ratios)
        ok = np.all(np.abs(steps - np.rint(steps))
                    <= _GRID_RTOL * np.maximum(1.0, steps), axis=1)
        if ok.any():
            return t_ref / n[np.argmax(ok)]
    return None


def _modes(sys):
    """Undamped natural frequencies (rad/s) and decay rates (1/s) of the
    non-zero poles of `sys` (continuous equivalents for discrete time)."""
    poles = np.atleast_1d(sys.poles()).astype(complex)
    if sys.isdtime(strict=True):
        dt = 1.0 if sys.dt is True else sys.dt
        poles = poles[poles != 0]
        poles = np.log(poles) / dt
    wn = np.abs(poles)
    keep = np.isfinite(wn) & (wn > 0)
    return wn[keep], -poles.real[keep]


def _samples_per_period():
    """The ``shapers.samples_per_period`` default, validated when used."""
    samples = config._get("samples_per_period")
    if isinstance(samples, (bool, np.bool_)) or not isinstance(
            samples, (int, np.integer)) or samples < 2:
        raise ValueError(
            "ct.config.defaults['shapers.samples_per_period'] must be an "
            f"integer >= 2 (samples per shortest period), got {samples!r}")
    return int(samples)


def _default_timepts(sys, times, duration, samples):
    """Default uniform grid for impulse `times` ending at `duration` (s);
    returns (timepts, on_grid)."""
    wn, sigma = _modes(sys)
    discrete = sys.isdtime(strict=True)
    if wn.size:
        dt0 = 2 * np.pi / wn.max() / samples
        period = 2 * np.pi / wn.min()
        settle = 4.0 / sigma.min() if sigma.min() > 0 else np.inf
        tail = min(max(_TAIL_MIN_PERIODS * period, settle),
                   _TAIL_MAX_PERIODS * period)
    elif duration > 0:
        dt0 = duration / samples
        tail = duration
    else:
        raise ValueError(
            "cannot choose a default time grid: the plant has no non-zero "
            "poles and the shaper a zero duration; pass timepts")
    if discrete:
        if sys.dt is True:
            raise ValueError(
                "the plant has an unspecified sample time (dt=True); "
                "pass timepts")
        dt = float(sys.dt)
        on_grid = _on_grid(times, dt)
    else:
        # Estimate first: the common-grid search is bounded, the arange
        # of a stiff plant is not.
        _check_size((duration + tail) / dt0, wn, samples)
        dt = _common_sample_time(times, dt0)
        on_grid = dt is not None
        if dt is None:
            dt = dt0
    t_end = duration + tail
    num = _check_size(t_end / dt, wn, samples)
    return np.arange(num) * dt, on_grid


def _check_size(steps, wn, samples):
    """Number of samples of a default grid of `steps` sample times; refuse
    above _MAX_DEFAULT_SAMPLES with the estimate and the fixes."""
    steps = float(steps)
    if not steps < _MAX_DEFAULT_SAMPLES:
        ratio = (f" (the plant's modes span {wn.min():.3g} to "
                 f"{wn.max():.3g} rad/s)" if wn.size else "")
        raise ValueError(
            f"the default time grid would need about {steps:.3g} samples"
            f"{ratio}, more than {_MAX_DEFAULT_SAMPLES:,}; pass timepts= "
            "(a uniform grid of the span you need), or lower "
            "ct.config.defaults['shapers.samples_per_period'] (now "
            f"{samples})")
    return int(np.ceil(steps * (1 - 1e-12))) + 1


def _uniform(timepts):
    """Validate a user time grid; return (timepts, dt)."""
    try:
        timepts = np.asarray(timepts, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("timepts must be an array of real numbers") from None
    if timepts.ndim != 1 or timepts.size < 2:
        raise ValueError("timepts must be a 1-D array of at least 2 times")
    if not np.all(np.isfinite(timepts)):
        raise ValueError("timepts must be finite")
    steps = np.diff(timepts)
    dt = (timepts[-1] - timepts[0]) / (timepts.size - 1)
    if np.any(steps <= 0) or not np.allclose(
            steps, dt, rtol=_UNIFORM_RTOL, atol=0):
        raise ValueError("timepts must be uniformly spaced and increasing")
    return timepts, dt


def _command(inputs, ninputs, ntimes, transpose, given_timepts):
    """The unshaped command as an array of shape (ninputs, ntimes) (or
    (ntimes,) for a single-input plant given a 1-D array)."""
    try:
        inputs = np.asarray(inputs, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            "inputs must be a number or an array of numbers") from None
    if inputs.ndim == 0:
        if not np.isfinite(inputs):
            raise ValueError("inputs must be finite")
        shape = (ntimes,) if ninputs == 1 else (ninputs, ntimes)
        return np.full(shape, float(inputs))
    if not given_timepts:
        raise ct.ControlArgument(
            "timepts must be given when inputs is an array")
    if transpose and inputs.ndim == 2:
        inputs = inputs.T
    if inputs.ndim == 1 and ninputs == 1:
        expected = (ntimes,)
    else:
        expected = (ninputs, ntimes)
    if inputs.shape != expected:
        raise ct.ControlDimension(
            f"inputs must have shape {expected} (inputs x times), got "
            f"{inputs.shape}")
    if not np.all(np.isfinite(inputs)):
        raise ValueError("inputs must be finite")
    return inputs


def _legacy_keywords(kwargs, values, defaults):
    """Apply python-control 0.10's aliases and legacy keyword names.

    `values` maps each name of _ALIASES to the value given under that name;
    an alias or legacy name in `kwargs` replaces it (a legacy name with
    python-control's PendingDeprecationWarning), unless the name was given
    too (TypeError, as python-control).  Unknown keywords: TypeError.
    """
    for name in values:
        aliases, legacy = _ALIASES[name]
        for kw in legacy + aliases:
            if kw not in kwargs:
                continue
            if kw in legacy:
                _warn(f"alias `{kw}` is legacy name; use `{name}` "
                      "instead", PendingDeprecationWarning)
            value, default = values[name], defaults[name]
            if value is not None and not (np.ndim(value) == 0
                                          and value == default):
                raise TypeError(
                    f"multiple values for parameter `{name}` (via {kw})")
            values[name] = kwargs.pop(kw)
    _validate.check_kwargs(kwargs)
    return values
