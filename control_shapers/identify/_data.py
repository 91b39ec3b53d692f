"""Parsing and checks of the measured data given to estimate_modes."""


import control as ct
import numpy as np

from .. import _validate
from ..exceptions import ConvergenceWarning, ShaperWarning, _warn

__all__ = []

def _infer_kind(data, kind):
    if isinstance(data, ct.TimeResponseData):
        found = "time"
    elif isinstance(data, ct.FrequencyResponseData):
        found = "frequency"
    elif isinstance(data, (tuple, list, np.ndarray)):
        found = kind or "time"
        if found == "frequency":
            raise TypeError("frequency data must be a "
                            "control.FrequencyResponseData")
    else:
        raise TypeError("data must be a control.TimeResponseData, a "
                        "control.FrequencyResponseData or a tuple of "
                        f"arrays, got {type(data).__name__}")
    if kind is not None and kind != found:
        raise ct.ControlArgument(f"kind={kind!r} does not match data of "
                                 f"type {type(data).__name__}")
    return found


def _real_vector(value, name):
    arr = np.asarray(value)
    if arr.dtype.kind == "O":
        # ct.impulse_response records its (zero) input as objects.
        try:
            arr = arr.astype(float)
        except (TypeError, ValueError):
            pass
    arr = np.squeeze(_validate.real_array(arr, name))
    if arr.ndim != 1:
        raise ct.ControlMIMONotImplemented(
            f"{name} must be a 1-D signal (single input, single output), "
            f"got shape {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    return arr


def _time_arrays(data, inputs, timepts):
    if isinstance(data, ct.TimeResponseData):
        if data.ninputs > 1 or data.noutputs > 1 or data.ntraces > 1:
            raise ct.ControlMIMONotImplemented(
                "data: only single-input single-output responses (one "
                f"trace) are supported, got {data.ninputs} input(s), "
                f"{data.noutputs} output(s), {data.ntraces} trace(s)")
        if inputs is not None or timepts is not None:
            raise ct.ControlArgument("inputs and timepts are taken from the "
                                     "TimeResponseData; do not pass them")
        t, y, u = data.time, data.outputs, data.inputs
    elif isinstance(data, np.ndarray) and data.dtype.kind != "O":
        if timepts is None:
            raise ct.ControlArgument("timepts is needed when data is an "
                                     "array of outputs")
        t, y, u = timepts, data, inputs
    else:
        if len(data) not in (2, 3):
            raise ValueError("data must be (t, y) or (t, y, u), got a "
                             f"sequence of length {len(data)}")
        t, y = data[0], data[1]
        u = data[2] if len(data) == 3 else None
        if u is not None and inputs is not None:
            raise ct.ControlArgument("inputs given twice (in data and as "
                                     "inputs=)")
        u = inputs if u is None else u
        if timepts is not None:
            raise ct.ControlArgument("timepts given twice (in data and as "
                                     "timepts=)")
    stamp_eps = _resolution(t)
    t = _real_vector(t, "timepts")
    y = _real_vector(y, "outputs")
    if u is not None:
        u = _real_vector(u, "inputs")
    for name, arr in (("outputs", y), ("inputs", u)):
        if arr is not None and arr.size != t.size:
            raise ct.ControlDimension(
                f"{name} has {arr.size} samples but timepts has {t.size}")
    if t.size < 20:
        raise ValueError(f"data: at least 20 samples are needed, got {t.size}")
    if t.size > MAX_SAMPLES:
        raise ValueError(
            f"data: {t.size} samples is more than the {MAX_SAMPLES} "
            "estimate_modes takes; decimate the record to the band of "
            "interest (e.g. scipy.signal.decimate) or pass a spectrum")
    t = _uniform_grid(t, stamp_eps)
    _check_swapped(y, u)
    _check_clipping(y)
    _check_noisy_clipping(y)
    if t.size < _FEW_SAMPLES:
        _warn(
            f"estimate_modes: a record of {t.size} samples (under "
            f"{_FEW_SAMPLES}) gives intervals that rest on few residuals; "
            "record longer", ConvergenceWarning)
    return t, y, u


# Longest record taken (time data): about 10 s of estimation on one core.
MAX_SAMPLES = 2_000_000
_FEW_SAMPLES = 100


def _resolution(t):
    """Machine epsilon of the time stamps' own type (float32 stamps are
    rounded to 6e-8 of their magnitude, not 2e-16)."""
    dtype = np.asarray(t).dtype
    return float(np.finfo(dtype).eps) if dtype.kind == "f" else \
        float(np.finfo(float).eps)


def _uniform_grid(t, eps):
    """The uniform grid of `t`, from 0, after checks relative to the
    stamps' magnitude and precision.

    The stamps may depart from the grid by their rounding: a few eps of
    their magnitude (Unix-epoch or float32 stamps), or the quantum of
    stamps written with a fixed number of decimals (the smallest
    difference between two steps), under 5 % of the step; plus 1e-6 of
    the step.
    """
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.flatnonzero(dt <= 0)[0])
        raise ValueError(
            f"timepts must be strictly increasing (sample {k + 1} at "
            f"{t[k + 1]:.17g} s does not follow {t[k]:.17g} s); sort the "
            "record by time and remove repeated samples")
    step = (t[-1] - t[0]) / (t.size - 1)
    slack = 1e-6 * step + 8 * eps * np.max(np.abs(t))
    # Step values told apart beyond the stamps' floating-point rounding.
    levels = np.unique(np.round(dt / slack)) * slack
    if 1 < levels.size <= 8:          # rounded stamps: a few step values
        quantum = float(np.min(np.diff(levels)))
        if quantum < 0.05 * step:
            slack = max(slack, 1.01 * quantum)
    grid = t[0] + np.arange(t.size) * step
    if np.max(np.abs(t - grid)) > slack:
        raise ValueError("timepts must be a uniform grid (spread of the "
                         f"steps {np.ptp(dt):.3g} s for a mean step "
                         f"{step:.3g} s); resample the record")
    return np.arange(t.size) * step


def _check_swapped(y, u):
    """Raise if the output looks like a command and the input like a
    response: (t, u, y) passed for (t, y, u)."""
    if u is None:
        return
    few_y = np.unique(y).size <= 3
    if few_y and np.unique(u).size > max(10, u.size // 10):
        raise ValueError(
            f"data: the outputs take only {np.unique(y).size} distinct "
            "values while the inputs vary continuously; were the input "
            "and output swapped? Pass (t, y, u): time, output, input")


def _check_clipping(y):
    """Raise if the record sits repeatedly on its maximum or minimum.

    A saturated sensor or amplifier flattens every peak beyond its range:
    runs of >= 3 equal samples at the extreme value, at two or more places
    (a run at the record's start, rest before a test, does not count), or
    one run longer than 2 % of the record.
    """
    for extreme, label in ((y.max(), "maximum"), (y.min(), "minimum")):
        at = np.concatenate([[False], y == extreme, [False]])
        edges = np.flatnonzero(np.diff(at.astype(np.int8)))
        starts, ends = edges[0::2], edges[1::2]
        lengths = ends - starts
        runs = (lengths >= 3) & (starts > 0)
        if runs.sum() >= 2 or np.any(lengths[runs] > 0.02 * y.size):
            raise ValueError(
                f"outputs look clipped: {int(lengths[runs].sum())} samples "
                f"sit at the {label} {extreme:.6g} in {int(runs.sum())} "
                "flat run(s); fit an unsaturated record")


def _flat_runs(z, sigma):
    """(start, stop) of the runs of `z` that sit flat on its maximum
    within the noise: at least 20 consecutive samples within 8 `sigma` of
    the maximum (gaps of under 5 samples closed), with a scatter under
    1.6 `sigma` and, without their two
    end samples each side (the transit into the band), no curvature: a
    quadratic's second coefficient within 3 standard errors of zero (a
    smooth peak's cap is a parabola 4-8 `sigma` deep, 5 or more standard
    errors), neither at the record's start (rest before a test) nor at
    its end (a settled tail)."""
    band = np.concatenate([[False], z >= z.max() - 8.0 * sigma, [False]])
    edges = np.flatnonzero(np.diff(band.astype(np.int8)))
    # Noise makes a cap flicker across the band's edge: runs apart by
    # under 5 samples are one.
    starts, stops = list(edges[0::2]), list(edges[1::2])
    gaps = np.flatnonzero(np.array(starts[1:]) - np.array(stops[:-1]) < 5)
    for k in gaps[::-1]:
        del starts[k + 1], stops[k]
    runs = []
    for start, stop in zip(starts, stops):
        run = z[start + 2:stop - 2]
        if run.size < 16 or start == 0 or stop == z.size or \
                np.std(z[start:stop]) > 1.6 * sigma:
            continue
        x = np.arange(run.size) - (run.size - 1) / 2.0
        x2 = x ** 2 - np.mean(x ** 2)
        # Least squares of the centred x**2 term (orthogonal to 1 and x).
        curvature = (x2 @ run) / (x2 @ x2)
        if abs(curvature) <= 3.0 * sigma / np.sqrt(x2 @ x2):
            runs.append((start, stop))
    return runs


def _check_noisy_clipping(y):
    """Warn if the record sits, within its noise, on one level at its
    maximum or minimum in two or more flat runs (a saturated sensor
    followed by noise, or a clipped record that was filtered).  The
    noise level is read from the second differences (median absolute
    deviation); a noise-free record is `_check_clipping`'s."""
    d2 = y[2:] - 2 * y[1:-1] + y[:-2]
    sigma = 1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0)
    if not sigma > 0 or np.ptp(y) < 40.0 * sigma:
        return
    for sign, label in ((1.0, "maximum"), (-1.0, "minimum")):
        z = sign * y
        runs = _flat_runs(z, sigma)
        if len(runs) < 2:
            continue
        levels = np.array([np.mean(z[a:b]) for a, b in runs])
        if np.ptp(levels) <= 2.0 * sigma:
            _warn(
                f"estimate_modes: outputs look clipped: {len(runs)} flat "
                f"runs ({sum(b - a for a, b in runs)} samples) sit at the "
                f"{label} {sign * levels.mean():.6g} within the noise "
                f"(std {sigma:.3g}); the modes of a saturated record are "
                "wrong: fit an unsaturated record", ShaperWarning)


def _frequency_arrays(data):
    if data.ninputs > 1 or data.noutputs > 1:
        raise ct.ControlMIMONotImplemented(
            "data: only single-input single-output frequency responses "
            f"are supported, got {data.ninputs} input(s), {data.noutputs} "
            "output(s)")
    omega = np.asarray(data.omega, dtype=float)
    # frdata since python-control 0.10.2 (where fresp is deprecated).
    frdata = getattr(data, "frdata", None)
    h = np.asarray(data.fresp if frdata is None else frdata,
                   dtype=complex).reshape(-1)
    if not np.all(np.isfinite(h)):
        raise ValueError("data: the frequency response contains NaN or inf")
    if not np.all(np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("data: omega must be finite and > 0 rad/s")
    if omega.size < 10:
        raise ValueError("data: at least 10 frequencies are needed, got "
                         f"{omega.size}")
    return omega, h


def _psd_arrays(data, frequency_unit):
    if isinstance(data, np.ndarray) or len(data) != 2:
        raise ValueError("data must be a pair (w, psd) for kind='psd'")
    w = _real_vector(data[0], "data[0] (frequencies)")
    psd = _real_vector(data[1], "data[1] (psd)")
    if w.size != psd.size:
        raise ct.ControlDimension(f"psd has {psd.size} values but the "
                                  f"frequencies have {w.size}")
    if np.any(psd <= 0):
        raise ValueError("data[1] (psd) must be > 0")
    if np.any(w < 0) or np.any(np.diff(w) <= 0):
        raise ValueError("data[0] (frequencies) must be >= 0 and strictly "
                         "increasing")
    if w.size < 10:
        raise ValueError(f"data: at least 10 frequencies are needed, got "
                         f"{w.size}")
    keep = w > 0
    w, psd = w[keep], psd[keep]
    if frequency_unit == "Hz":
        w = 2 * np.pi * w
    return w, psd


def _input_step(u, t):
    """(index of the step, step height) of a step input.

    ``(0, None)`` for a zero or absent input, ``(None, None)`` for an
    input that is neither zero nor a step (a general input).
    """
    if u is None or not np.any(u):
        return 0, None
    final = u[-1]
    # Levels equal to 1e-9 of the input's own scale (a step of 1 nm in
    # metres is a step).
    tol = 1e-9 * np.max(np.abs(u))
    # The first sample at the final level after the last one away from it.
    away = np.flatnonzero(np.abs(u - final) > tol)
    k0 = away[-1] + 1 if away.size else 0
    before = u[0] if k0 > 0 else 0.0
    if k0 > 0 and np.any(np.abs(u[:k0 - 1] - before) > tol):
        return None, None             # a general input
    height = final - before
    if height == 0:
        return 0, None
    return k0, height
