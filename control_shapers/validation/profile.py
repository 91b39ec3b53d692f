r"""The control profile of designs over time, as a staircase.

:func:`profile_response` evaluates the command :math:`u(t) = \sum_i A_i H(t
- T_i)` of designs (the shaped unit step of a time-delay filter, or a
bang-bang profile) at its steps and returns a :class:`ProfileResponse`,
whose :meth:`~ProfileResponse.plot` draws it with
:func:`~control_shapers.profile_plot` (the python-control response/plot
pattern).
"""

import numpy as np

from ..residual._equal import same_fields
from ..shapers.shaper import _as_steps
from ..shapers.smoother import Smoother

__all__ = ["profile_response", "ProfileResponse"]

# Samples over a smoother's duration at which its command is drawn.
_SMOOTHER_SAMPLES = 256


class ProfileResponse:
    """The staircase commands of several designs over one time range.

    Created by :func:`profile_response`; :meth:`plot` draws it with
    :func:`~control_shapers.profile_plot`.

    Parameters
    ----------
    timepts : list of ndarray
        For each design, the times in seconds where its command changes
        inside the range, preceded by the range's start and followed by
        its end.
    levels : list of ndarray
        For each design, the command ``u`` held from each of its
        `timepts` to the next (same length; the last value is ``u`` at
        the end).
    labels : list of str
        Name of each design.
    """

    def __init__(self, timepts, levels, labels):
        self.timepts = list(timepts)
        self.levels = list(levels)
        self.labels = list(labels)

    def plot(self, *args, **kwargs):
        """Draw with :func:`~control_shapers.profile_plot`.

        Parameters
        ----------
        *args, **kwargs
            Passed to :func:`~control_shapers.profile_plot`.

        Returns
        -------
        control.ControlPlot
            The plot.
        """
        from ..plot import profile_plot  # noqa: PLC0415
        return profile_plot(self, *args, **kwargs)

    def __eq__(self, other):
        """Field by field, arrays by value (NaN equal to NaN): a pickled or
        deep-copied object equals its original."""
        return same_fields(self, other)

    __hash__ = None

    def __repr__(self):
        return f"ProfileResponse({len(self.labels)} profile(s))"


def _time_range(timepts):
    """(start, end) of a `timepts` argument: finite, increasing."""
    try:
        times = np.asarray(timepts, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError("timepts must be an array of times in seconds, got "
                        f"{timepts!r:.60}") from None
    if times.size < 2 or not np.all(np.isfinite(times)) \
            or not times[-1] > times[0]:
        raise ValueError("timepts must hold at least two finite times, the "
                         f"last after the first, got {timepts!r:.60}")
    return float(times[0]), float(times[-1])


def _steps(design):
    """The staircase of a design: its steps, or a smoother's exact FIR at
    ``duration / _SMOOTHER_SAMPLES``, whose step response is the smoothed
    unit step at every sample (held until the next)."""
    inner = design
    if isinstance(design, dict):        # a design result
        inner = design.get("smoother") or design.get("shaper")
    if isinstance(inner, Smoother):
        return inner.digitize(inner.duration / _SMOOTHER_SAMPLES)
    return _as_steps(design)


def profile_response(profiles, timepts=None):
    r"""The control profiles of designs, as in the paper's Figs. 5 and 8.

    Each profile is the staircase :math:`u(t) = \sum_i A_i H(t - T_i)` of its
    steps: the shaped unit step of a time-delay filter, or a bang-bang
    profile.  A :class:`~control_shapers.Smoother`'s profile is its
    smoothed unit step :math:`\int_0^t w`, exact at 256 samples over its
    duration and held between them: the command of its exact FIR
    (:meth:`Smoother.digitize <control_shapers.Smoother.digitize>`) at
    that sample time.

    Parameters
    ----------
    profiles : design or list of designs
        Shapers, smoothers, bang-bang profiles (anything with
        ``to_shaper()``) or design results with a ``shaper`` or
        ``profile`` field.
    timepts : array_like, optional
        Time range, seconds (only its first and last values are used,
        increasing and finite); default from 0 to 1.1 times the longest
        profile.

    Returns
    -------
    ProfileResponse
        The staircase of every profile, with ``.plot()``.

    Raises
    ------
    TypeError
        If a profile is not a design, or `timepts` is not numbers.
    ValueError
        For no profiles, or a `timepts` that is not an increasing range.

    Examples
    --------
    >>> import control_shapers as cs
    >>> resp = cs.profile_response(cs.BangBang([1.0], 2.0), timepts=[0, 3])
    >>> resp.timepts[0], resp.levels[0]
    (array([0., 1., 2., 3.]), array([ 1., -1.,  0.,  0.]))
    """
    items = list(profiles) if isinstance(profiles, (list, tuple)) else \
        [profiles]
    if not items:
        raise ValueError("profiles must not be empty")
    steps = [_steps(p) for p in items]
    if timepts is None:
        start, end = 0.0, 1.1 * max(s.duration for s in steps) or 1.0
    else:
        start, end = _time_range(timepts)
    times, levels = [], []
    for s in steps:
        at = np.asarray(s.times)
        t = np.concatenate([[start], at[(at > start) & (at < end)], [end]])
        # u(t) = sum of the amplitudes of the steps at or before t
        # (times sorted: a cumulative sum read at searchsorted).
        cumulative = np.concatenate([[0.0], np.cumsum(s.amplitudes)])
        times.append(t)
        levels.append(cumulative[np.searchsorted(at, t, side="right")])
    labels = [s.name or f"profile[{k}]" for k, s in enumerate(steps)]
    return ProfileResponse(times, levels, labels)
