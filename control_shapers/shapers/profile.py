r"""The bang-bang profile value type: a piecewise-constant command.

A bang-bang profile is the piecewise-constant command

    u(t) = L_j  for  t_j <= t < t_{j+1},   t_0 = 0,  t_{k+1} = T_f,

with levels ``L_j`` inside :math:`|u| \le u_{\max}` (by default ``+u_max, -u_max,
+u_max, ...``, the time-optimal structure of paper Eqs. 8 and 20) and
``u = 0`` after the final time ``T_f``.  It is a step sequence
:math:`u = \sum_i A_i H(t - T_i)` (:meth:`BangBang.steps`), so the closed-form
engine (:mod:`control_shapers.residual.engine`) takes it like a :class:`Shaper`.
:mod:`control_shapers.design.bangbang` designs such profiles and
:func:`~control_shapers.bangbang_response` simulates them.
"""

import numpy as np

from .. import _validate
from ._value import _ValueType
from .shaper import Shaper

__all__ = ["BangBang"]

# Relative tolerance of the level and ordering checks (rounding of
# optimizer output must not make a valid profile invalid).
_TOL = 1e-12


def _alternating(num_levels, u_max):
    """``u_max * (+1, -1, +1, ...)`` of length `num_levels`."""
    return u_max * (1.0 - 2.0 * (np.arange(num_levels) % 2))


class BangBang(_ValueType):
    r"""Piecewise-constant (bang-bang) command with switch times.

    The command is :math:`u(t)` = ``levels[j]`` on :math:`[t_j, t_{j+1})` with
    :math:`t_0 = 0`, :math:`t_1, \dots, t_k` the switch times and
    :math:`t_{k+1} = t_\mathrm{final}`;
    ``u = 0`` before 0 and from `t_final` on.

    Parameters
    ----------
    switch_times : array_like
        Switch times ``t_1 <= ... <= t_k`` in seconds, inside
        ``[0, t_final]`` (may be empty).
    t_final : float
        Final time ``T_f`` in seconds (> 0), where the command returns to
        0: the end of the maneuver.
    u_max : float
        Control bound (> 0), in the units of the plant input (e.g. N).
    levels : array_like, optional
        The ``k + 1`` control levels (units of `u_max`), each with
        :math:`|\mathrm{level}| \le u_{\max}`.  Default: the bang-bang levels ``+u_max,
        -u_max, +u_max, ...`` (Eqs. 8 and 20).
    name : str, optional
        Name used in printouts and plot legends.

    Attributes
    ----------
    switch_times : ndarray
        Read-only switch times (s).
    t_final : float
        Final time (s).
    levels : ndarray
        Read-only control levels (units of `u_max`).
    u_max : float
        The control bound.
    name : str or None
    duration : float
        Duration of the maneuver in seconds (= `t_final`).
    num_switches : int
        Number of switch times k.

    Raises
    ------
    ValueError
        If the switch times are not finite, sorted and inside
        ``[0, t_final]``, `t_final` or `u_max` is not positive, or
        `levels` has the wrong length or leaves :math:`|u| \le u_{\max}`.

    Examples
    --------
    The rigid-body time-optimal move of a unit mass by 1 (switch at 1 s):

    >>> import control_shapers as cs
    >>> profile = cs.BangBang([1.0], 2.0)
    >>> profile.levels
    array([ 1., -1.])
    >>> amplitudes, times = profile.steps()
    >>> amplitudes, times
    (array([ 1., -2.,  1.]), array([0., 1., 2.]))
    >>> profile.sample([0.0, 0.5, 1.5, 2.5])
    array([ 1.,  1., -1.,  0.])
    """

    def __init__(self, switch_times, t_final, *, u_max=1.0, levels=None,
                 name=None):
        times = _validate.real_array(switch_times, "switch_times")
        if times.ndim > 1:
            raise ValueError("switch_times must be one-dimensional")
        times = times.reshape(-1)
        t_final = _validate.positive(t_final, "t_final")
        u_max = _validate.positive(u_max, "u_max")
        if not np.all(np.isfinite(times)):
            raise ValueError("switch_times must be finite")
        slack = _TOL * max(1.0, t_final)
        if np.any(np.diff(times) < -slack):
            raise ValueError("switch_times must be sorted (non-decreasing)")
        if times.size and (times[0] < -slack or times[-1] > t_final + slack):
            raise ValueError(f"switch_times must lie in [0, t_final] = "
                             f"[0, {t_final:g}] s, got [{times[0]:g}, "
                             f"{times[-1]:g}]")
        times = np.clip(np.maximum.accumulate(times), 0.0, t_final) \
            if times.size else times
        if levels is None:
            levels = _alternating(times.size + 1, u_max)
        else:
            levels = _validate.real_array(levels, "levels").reshape(-1)
            if levels.size != times.size + 1:
                raise ValueError(f"levels must have len(switch_times) + 1 = "
                                 f"{times.size + 1} entries, got "
                                 f"{levels.size}")
            if not np.all(np.isfinite(levels)):
                raise ValueError("levels must be finite")
            if np.any(np.abs(levels) > u_max * (1 + 1e-9)):
                raise ValueError(f"levels must satisfy |level| <= u_max = "
                                 f"{u_max:g}, got max |level| = "
                                 f"{np.abs(levels).max():g}")
        if name is not None and not isinstance(name, str):
            raise TypeError(f"name must be a string, got {type(name).__name__}")
        times.setflags(write=False)
        levels.setflags(write=False)
        self._switch_times = times
        self._levels = levels
        self._t_final = t_final
        self._u_max = u_max
        self._name = name

    @classmethod
    def antisymmetric(cls, switch_times, *, u_max=1.0, levels=None,
                      name=None):
        r"""Profile antisymmetric about the mid-maneuver time (Eq. 47).

        Parameters
        ----------
        switch_times : array_like
            :math:`T_1 \le \dots \le T_n \le T_{n+1}` in seconds: the switch times
            of the first half and, last, the mid-maneuver time
            :math:`T_{n+1} > 0`.  The profile has :math:`2n + 1` switches,
            :math:`T_1, \dots, T_n, T_{n+1}, 2 T_{n+1} - T_n, \dots, 2 T_{n+1} - T_1`,
            and ends at :math:`T_f = 2 T_{n+1}`.
        u_max : float
            Control bound (> 0), units of the plant input.
        levels : array_like, optional
            The ``n + 1`` levels of the first half (default ``+u_max,
            -u_max, ...``); the second half is their negated mirror
            image, :math:`u(T_f - t) = -u(t)`.
        name : str, optional
            Name of the profile.

        Returns
        -------
        BangBang

        Examples
        --------
        Eq. 50 of the paper (time-optimal floating-oscillator move):

        >>> import control_shapers as cs
        >>> profile = cs.BangBang.antisymmetric([1.0027, 2.1089])
        >>> profile.switch_times.round(4)
        array([1.0027, 2.1089, 3.2151])
        >>> profile.t_final
        4.2178
        """
        half = np.array(switch_times, dtype=float).reshape(-1)
        if half.size < 1:
            raise ValueError("switch_times must give at least the "
                             "mid-maneuver time")
        if not np.all(np.isfinite(half)):
            raise ValueError("switch_times must be finite")
        mid = half[-1]
        if not mid > 0:
            raise ValueError(f"the mid-maneuver time switch_times[-1] must "
                             f"be > 0, got {mid:g}")
        first = half[:-1]
        full = np.concatenate([first, [mid], (2 * mid - first)[::-1]])
        u_max = _validate.positive(u_max, "u_max")
        if levels is None:
            levels = _alternating(first.size + 1, u_max)
        else:
            levels = np.array(levels, dtype=float).reshape(-1)
            if levels.size != first.size + 1:
                raise ValueError(f"levels must have len(switch_times) = "
                                 f"{first.size + 1} entries (the first "
                                 f"half), got {levels.size}")
        all_levels = np.concatenate([levels, -levels[::-1]])
        return cls(full, 2 * mid, u_max=u_max, levels=all_levels, name=name)

    # -- data --------------------------------------------------------------
    @property
    def switch_times(self):
        """Switch times in seconds (read-only array)."""
        return self._switch_times

    @property
    def t_final(self):
        """Final time in seconds."""
        return self._t_final

    @property
    def duration(self):
        """Duration of the maneuver in seconds (= `t_final`)."""
        return self._t_final

    @property
    def levels(self):
        """Control levels on the ``k + 1`` intervals (read-only array)."""
        return self._levels

    @property
    def u_max(self):
        """The control bound."""
        return self._u_max

    @property
    def name(self):
        """Name of the profile (str or None)."""
        return self._name

    @property
    def num_switches(self):
        """Number of switch times k."""
        return self._switch_times.size

    def is_antisymmetric(self, rtol=1e-9):
        """True if :math:`u(T_f - t) = -u(t)` (within `rtol` of `t_final`).

        Parameters
        ----------
        rtol : float
            Tolerance relative to `t_final` (times) and `u_max` (levels).

        Returns
        -------
        bool
            Whether the profile is antisymmetric about ``T_f / 2``.
        """
        tol = rtol * self._t_final
        return bool(np.allclose(self._switch_times,
                                self._t_final - self._switch_times[::-1],
                                rtol=0, atol=tol)
                    and np.allclose(self._levels, -self._levels[::-1],
                                    rtol=0, atol=rtol * self._u_max))

    def with_name(self, name):
        """The same profile under another name.

        Parameters
        ----------
        name : str or None
            The new name.

        Returns
        -------
        BangBang
            Same switch times, final time and levels.
        """
        return BangBang(self._switch_times, self._t_final, u_max=self._u_max,
                        levels=self._levels, name=name)

    # -- conversions -------------------------------------------------------
    def steps(self):
        r"""The step sequence :math:`u = \sum_i A_i H(t - T_i)`.

        Returns
        -------
        amplitudes : ndarray (k + 2,)
            :math:`L_0, L_1 - L_0, \dots, L_k - L_{k-1}, -L_k` (units of `u_max`).
        times : ndarray (k + 2,)
            ``0, t_1, ..., t_k, T_f`` in seconds.  The last step returns
            the command to 0 at the final time.
        """
        lv = self._levels
        amplitudes = np.concatenate([[lv[0]], np.diff(lv), [-lv[-1]]])
        times = np.concatenate([[0.0], self._switch_times, [self._t_final]])
        return amplitudes, times

    def to_shaper(self, *, name=None):
        """The step sequence as a :class:`~control_shapers.Shaper`.

        A unit step through the returned shaper is this profile, so
        ``shaped_response(plant, profile.to_shaper(), inputs=1.0)`` and the
        residual engine take it.  Coinciding times are merged.

        Parameters
        ----------
        name : str, optional
            Name of the shaper (default the profile's name).

        Returns
        -------
        Shaper
            The steps of :meth:`steps` as impulses.
        """
        amplitudes, times = self.steps()
        return Shaper(amplitudes, times, name=name or self._name)

    def sample(self, timepts):
        """The command ``u(t)`` at the times `timepts` (seconds).

        The command is right-continuous: at a switch time it has the new
        level, and it is 0 before 0 and from `t_final` on.

        Parameters
        ----------
        timepts : array_like
            Times in seconds.

        Returns
        -------
        ndarray
            ``u`` (units of `u_max`), same shape as `timepts`.

        Raises
        ------
        TypeError
            If `timepts` are not real numbers (strings and booleans
            included, which numpy would read as numbers).
        ValueError
            If a time is NaN (infinite times are before or after the
            profile: 0).
        """
        t = _validate.real_array(timepts, "timepts")
        if np.isnan(t).any():
            raise ValueError("timepts must not be NaN")
        edges = np.concatenate([[0.0], self._switch_times])
        index = np.searchsorted(edges, t, side="right") - 1
        values = self._levels[np.clip(index, 0, self._levels.size - 1)]
        return np.where((t < 0) | (t >= self._t_final), 0.0, values)

    # -- printing and comparison ---------------------------------------------
    def allclose(self, other, rtol=1e-9, atol=1e-12):
        """True if `other` has the same switch times, final time and levels.

        Parameters
        ----------
        other : BangBang
            The profile to compare with.
        rtol, atol : float
            Tolerances of :func:`numpy.allclose` on the times (seconds)
            and the levels (units of `u_max`).

        Returns
        -------
        bool
            False for a non-profile or another number of switches.

        Raises
        ------
        TypeError, ValueError
            If `rtol` or `atol` is not a finite real number >= 0.
        """
        return self._allclose(other, rtol, atol)

    def _compared(self):
        return (self._switch_times, np.atleast_1d(self._t_final),
                self._levels)

    def __repr__(self):
        times = np.array2string(self._switch_times, precision=6,
                                separator=", ")
        default = np.array_equal(self._levels,
                                 _alternating(self._levels.size, self._u_max))
        extra = "" if default else ", levels=" + np.array2string(
            self._levels, precision=6, separator=", ")
        extra += f", u_max={self._u_max:g}" if self._u_max != 1 else ""
        extra += f", name={self._name!r}" if self._name is not None else ""
        return f"BangBang({times}, {self._t_final:.6g}{extra})"

    def __str__(self):
        title = self._name or "BangBang"
        lines = [f"{title}: {self.num_switches} switch(es), final time "
                 f"{self._t_final:.6g} s, |u| <= {self._u_max:g}",
                 f"{'from [s]':>12}  {'to [s]':>12}  {'level':>10}"]
        edges = np.concatenate([[0.0], self._switch_times, [self._t_final]])
        for lo, hi, lv in zip(edges[:-1], edges[1:], self._levels):
            lines.append(f"{lo:>12.6f}  {hi:>12.6f}  {lv:>10.6g}")
        return "\n".join(lines)
