"""Impulse-sequence helpers of :class:`~control_shapers.Shaper` (private).

The merge of (nearly) equal impulse times, and the impulse split of
:meth:`Shaper.digitize <control_shapers.Shaper.digitize>`.
"""


import control as ct
import numpy as np
from scipy.optimize import brentq

from .. import _validate
from ..exceptions import RoundingWarning, _warn

__all__ = []

# Impulses closer than this (relative to the duration) are one impulse:
# cascades produce equal times up to rounding.
_MERGE_RTOL = 1e-12
# Largest FIR filter to_tf builds (taps): beyond it the dense numerator
# would take gigabytes, and python-control could not use it anyway.
_MAX_TAPS = 10 ** 7
# Frequencies evaluated at once by residual_vibration: the phasor works on
# a (frequencies x impulses) array, kept to about this many elements.
_CHUNK_ELEMENTS = 2 ** 20


def _distinct_poles(poles):
    """Distinct poles, relative tolerance 1e-9 (cascades repeat them)."""
    out = []
    for p in np.asarray(poles, dtype=complex).reshape(-1):
        if not any(abs(p - q) <= 1e-9 * max(1.0, abs(p)) for q in out):
            out.append(p)
    return np.array(out, dtype=complex)


def _merge(amplitudes, times):
    """Sort by time and sum the amplitudes of (nearly) equal times.

    Times within ``_MERGE_RTOL * max(times)`` of the FIRST time of a cluster
    are one impulse (cascades produce equal times up to rounding).  The
    rule is relative, so it holds at any time scale (a 1e13 rad/s mode
    has a 3e-13 s shaper), and it cannot chain: impulses spaced just
    under the tolerance are not swallowed one after another.
    """
    order = np.argsort(times, kind="stable")
    times = times[order]
    amplitudes = amplitudes[order]
    if times.size < 2:
        return amplitudes, times
    tol = _MERGE_RTOL * times[-1]
    close = np.diff(times) <= tol
    if not np.any(close):
        return amplitudes, times
    # Runs of close neighbours; a run whose span is within the tolerance
    # is one impulse (the common case), a longer run is cut greedily from
    # its first time (rare: only impulses spaced about the tolerance).
    starts = np.flatnonzero(np.concatenate(([True], ~close)))
    ends = np.append(starts[1:], times.size)
    keep = np.zeros(times.size, dtype=bool)
    keep[starts] = True
    for first, stop in zip(starts[times[ends - 1] - times[starts] > tol],
                           ends[times[ends - 1] - times[starts] > tol]):
        anchor = first
        while anchor < stop:
            keep[anchor] = True
            anchor = first + np.searchsorted(
                times[first:stop], times[anchor] + tol, side="right")
    starts = np.flatnonzero(keep)
    return np.add.reduceat(amplitudes, starts), times[starts]


def _split_impulse(amp, pos, dt, poles):
    """Split the impulse `amp` at ``pos * dt`` over ``2 m`` samples so that
    the filter keeps its value at the m design `poles`.

    Returns the sample indices and their amplitudes.
    """
    m = poles.size
    # 2m samples around t, none before 0.
    first = max(np.floor(pos) - (m - 1), 0.0)
    index = first + np.arange(2 * m)
    # Re/Im of sum_j a_j exp(-s k_j dt) = A exp(-s t).
    phasor = np.exp(-np.multiply.outer(poles, index * dt))
    target = amp * np.exp(-poles * pos * dt)
    system = np.vstack([phasor.real, phasor.imag])
    rhs = np.concatenate([target.real, target.imag])
    if np.linalg.cond(system) > 1e12:
        raise ValueError(
            f"cannot split the impulse at t={pos * dt:g} s over the samples "
            f"of dt={dt:g} s: two design modes alias onto each other at "
            "this sample time; use a smaller dt")
    return index, np.linalg.solve(system, rhs)


def _check_nyquist(poles, dt):
    """Refuse a sample time at which a design mode aliases (split)."""
    wd = float(np.max(poles.imag))
    if wd * dt >= np.pi * (1 - 1e-9):
        raise ValueError(
            f"dt={dt:g} s is too coarse for method='split': the design mode "
            f"with damped frequency wd={wd:.4g} rad/s is above the Nyquist "
            f"frequency pi/dt={np.pi / dt:.4g} rad/s; use dt < pi/wd = "
            f"{np.pi / wd:.4g} s (half the shortest damped design period), "
            "or method='nearest' or 'linear'")


def _place_on_grid(amplitudes, times_in, dt, method, poles):
    """The impulses of :meth:`Shaper.digitize` on the grid ``k dt``: the
    amplitudes and times (before merging), the DC gain restored for
    ``'split'``."""
    exact = times_in / dt
    steps = np.rint(exact)
    on_grid = np.abs(exact - steps) <= 1e-9 * np.maximum(1.0, exact)
    amps, times = [], []
    for amp, pos, ok in zip(amplitudes, exact, on_grid):
        if ok or method == "nearest":
            amps.append([amp])
            times.append([np.rint(pos) * dt])
        elif method == "linear":
            low = np.floor(pos)
            frac = pos - low
            amps.append([amp * (1 - frac), amp * frac])
            times.append([low * dt, (low + 1) * dt])
        else:
            index, split = _split_impulse(amp, pos, dt, poles)
            amps.append(split)
            times.append(index * dt)
    amps = np.concatenate(amps)
    total = amplitudes.sum()
    if method == "split" and abs(total) > 1e-12 * np.abs(
            amplitudes).sum():
        # One common factor keeps the zeros and restores the DC gain;
        # below the Nyquist frequency the split sums stay well away
        # from zero (checked, never divided by rounding).
        split_sum = amps.sum()
        if not split_sum * total > 0 or abs(split_sum) < 1e-6 * np.abs(
                amps).sum():
            raise ValueError(
                f"cannot keep the DC gain with method='split' at "
                f"dt={dt:g} s: the split impulses sum to {split_sum:.3g} "
                f"instead of about {total:.3g}; use a smaller dt")
        amps = amps * (total / split_sum)
    return amps, np.concatenate(times)


def _sampled_command(timepts, inputs, *, finite_times=False):
    """The step `dt` of the uniform grid `timepts` and the command
    `inputs` on it (a number: a step from ``timepts[0]``), checked; the
    arguments of :meth:`Shaper.shape` and :meth:`Smoother.shape`."""
    timepts = _validate.real_array(timepts, "timepts", finite=finite_times)
    if timepts.ndim != 1 or timepts.size < 2:
        raise ValueError("timepts must be a 1-D array of >= 2 points")
    dt = np.diff(timepts)
    # Relative to the step: grids far from t = 0 carry rounding of
    # order eps * |t| in every difference.
    if np.any(dt <= 0) or not np.allclose(dt, dt[0], rtol=1e-6, atol=0):
        raise ValueError("timepts must be uniformly spaced and increasing")
    inputs = _validate.real_array(inputs, "inputs", finite=True)
    if inputs.ndim == 0:
        inputs = np.full(timepts.shape, float(inputs))
    if inputs.shape[-1] != timepts.size:
        raise ct.ControlDimension(
            f"inputs has {inputs.shape[-1]} samples along its last axis, "
            f"timepts has {timepts.size}")
    return dt[0], inputs


def _delay_sum(amplitudes, times, inputs, dt):
    r""":math:`\sum_i A_i u(t - T_i)` on a grid of step `dt` (:meth:`Shaper.shape`):
    linear interpolation between samples, zero before the start."""
    n = inputs.shape[-1]
    out = np.zeros_like(inputs)
    index = np.arange(n)
    for amp, delay in zip(amplitudes.tolist(), times.tolist()):
        shift = delay / dt
        whole = np.floor(shift + 1e-9)
        frac = max(shift - whole, 0.0)
        if frac < 1e-9:
            frac = 0.0
        # Sample k of the delayed command is u((k - shift) dt): between
        # samples k - whole - 1 and k - whole, and zero wherever that
        # instant is before the start.
        after = index - int(whole)
        before = after - 1
        valid = (before >= 0) if frac > 0 else (after >= 0)
        lo = inputs[..., np.clip(after, 0, n - 1)]
        hi = inputs[..., np.clip(before, 0, n - 1)]
        out += amp * np.where(valid, (1 - frac) * lo + frac * hi, 0.0)
    return out


def _band_edges(excess, wn):
    """Edges of the band around `wn` where ``excess(w) <= 0``
    (:meth:`Shaper.insensitivity`): a geometric scan then Brent's method."""
    edges = []
    for end in (wn * 1e-3, wn * 100.0):
        # A geometric scan fine enough not to step over a hump.
        grid = np.geomspace(wn, end, 4001)
        values = excess(grid)
        above = np.flatnonzero(values > 0)
        if above.size == 0:
            edges.append(np.inf if end > wn else 0.0)
            continue
        k = above[0]
        edges.append(brentq(excess, grid[k - 1], grid[k],
                            xtol=1e-14 * wn, rtol=1e-12))
    low, high = edges
    return low, high


def _split_poles(zeros_at, wn, zeta):
    """The design poles that ``digitize(method='split')`` keeps: `wn`
    (undamped natural frequencies, rad/s) and `zeta`, or the shaper's own
    zeros `zeros_at` by default."""
    if wn is None and zeta is None:
        return zeros_at
    if wn is None:
        if not zeros_at.size:
            raise ct.ControlArgument("zeta needs wn for a shaper "
                                     "without design modes")
        wn = np.abs(zeros_at)
    wn = _validate.frequency_array(wn, "wn").reshape(-1)
    zeta = _validate.damping_array(
        0.0 if zeta is None else zeta, "zeta").reshape(-1)
    wn, zeta = np.broadcast_arrays(wn, zeta)
    return -zeta * wn + 1j * wn * np.sqrt(1 - zeta ** 2)


def _sample_indices(times, dt, rounding):
    """Sample index of every impulse time, checked or rounded per
    `rounding`."""
    if rounding not in (None, "nearest"):
        raise ValueError(
            f"rounding must be None or 'nearest', got {rounding!r}")
    exact = times / dt
    steps = np.rint(exact).astype(int)
    off = np.abs(exact - steps) > 1e-9 * np.maximum(1.0, exact)
    if np.any(off):
        if rounding is None:
            raise ValueError(
                f"impulse times {times[off]} are not multiples of "
                f"dt={dt}; pass rounding='nearest' or use digitize()")
        _warn(
            f"{np.count_nonzero(off)} impulse time(s) rounded to the "
            f"nearest multiple of dt={dt}", RoundingWarning)
    return steps
