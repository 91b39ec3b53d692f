"""Plots of shapers: the impulse sequence, the residual vibration over a
band of frequencies and the control profile over time.

:func:`impulse_plot` draws :class:`~control_shapers.Shaper` values;
:func:`residual_vibration_plot` and :func:`profile_plot` draw the data of
:func:`~control_shapers.residual_vibration_response` and
:func:`~control_shapers.profile_response`.
"""

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from .. import _validate
from ..residual.vibration import ResidualVibrationResponse
from ..shapers.shaper import Shaper
from ..validation.profile import ProfileResponse
from ._axes import (
    COMMAND_LABEL,
    _as_list,
    _check_legend_loc,
    _cycle,
    _get_axes,
    _impulse_marker,
    _include_zero,
    _labels,
    _legend,
    _lines_array,
    _rc,
    _set_title,
)

__all__ = ["impulse_plot", "residual_vibration_plot", "profile_plot"]

# Keywords of impulse_plot that style the stems only (the markers get
# their own line style and the stems' color).
_LINE_ONLY = {"linestyle", "ls", "color", "c", "marker", "drawstyle", "ds",
              "dashes", "linewidth", "lw"}


# Coincident markers (that overlap: nearly the same time and amplitude,
# as fractions of the impulses' spans) are drawn concentric: each this
# many points larger than the one drawn on top of it: a ring of each
# shows.
_COINCIDENT = 0.015
_MARKER_STEP = 2.0


def _coincidence_ranks(shapers):
    """For each shaper, an int array (one per impulse) of how many
    concentric markers are drawn above that impulse's: 0 if no later
    shaper has an impulse there, else one more than the largest rank of
    those later impulses (so each coincident marker is larger than all
    drawn above it)."""
    points = [np.column_stack([np.asarray(s.times, dtype=float),
                               np.asarray(s.amplitudes, dtype=float)])
              for s in shapers]
    # The spans of the axes: the baseline at 0 is in view.
    every = np.vstack(points + [np.zeros((1, 2))])
    span = np.ptp(every, axis=0)
    span = np.where(span > 0, span, 1.0)
    ranks = [np.zeros(len(p), dtype=int) for p in points]
    for a in range(len(shapers) - 1, -1, -1):
        for b in range(a + 1, len(shapers)):
            gap = np.abs(points[a][:, None, :] - points[b][None, :, :]) \
                / span
            near = np.all(gap <= _COINCIDENT, axis=2)       # (n_a, n_b)
            above = np.where(near, ranks[b][None, :] + 1, 0).max(axis=1)
            ranks[a] = np.maximum(ranks[a], above)
    return ranks


# -- impulses ----------------------------------------------------------------
def impulse_plot(shapers, *fmt, ax=None, label=None, title=None,
                 legend_loc=None, rcParams=None, **kwargs):
    """Stem plot of the impulse sequences of one or more shapers.

    Parameters
    ----------
    shapers : Shaper or list of Shaper
        The shapers; one color each.
    *fmt : str, optional
        Matplotlib format string (e.g. ``'r'``) for the stems and markers.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into.  Default: the current figure if it has one axes,
        else a new figure.
    label : str or list of str, optional
        Legend labels, one per shaper.  Default: the shapers' names
        (``'shaper[k]'`` for unnamed ones).
    title : str or False, optional
        Figure title; default "Impulse sequence of <names>" (only when `ax`
        is not given); False for none.
    legend_loc : str or int or False, optional
        Legend location (matplotlib ``loc``, or 'outside').  Default: the
        first corner that covers no data, with a legend only for more
        than one shaper; False suppresses it.
    rcParams : dict, optional
        Matplotlib rc parameters; default
        ``ct.config.defaults['ctrlplot.rcParams']``.
    **kwargs
        Passed to ``matplotlib.axes.Axes.plot`` for stems and markers.

    Returns
    -------
    control.ControlPlot
        ``lines[0, 0]`` lists two ``Line2D`` per shaper: the stems (one
        line with breaks) and the markers (which carry the legend label).
        The x axis is time in seconds, the y axis the (dimensionless)
        amplitude.

    Notes
    -----
    Each shaper has a marker shape and fill of its own (full, then open,
    then half-filled), so that up to 24 shapers read apart in grey.  Where
    impulses of several shapers coincide (nearly the same time and
    amplitude), each stays visible at its true time: the markers are
    concentric, each earlier shaper's larger (an unlabelled marker line
    under the later ones, not in ``lines``).

    Examples
    --------
    >>> import control_shapers as cs
    >>> cplt = cs.impulse_plot(cs.Shaper([0.5, 0.5], [0, 1.5], name='ZV'))
    >>> cplt.axes[0, 0].get_xlabel()
    'Time [s]'
    """
    shapers = _as_list(shapers, Shaper, "shapers")
    names = [s.name or f"shaper[{k}]" for k, s in enumerate(shapers)]
    labels = _labels(label, names)
    _check_legend_loc(legend_loc)
    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created = _get_axes(ax, (1, 1))
        axes = axs[0, 0]
        lines = _lines_array((1, 1))
        if not any(line.get_gid() == "impulse_baseline"
                   for line in axes.get_lines()):
            axes.axhline(0.0, color="0.4", linewidth=0.8,
                         label="_nolegend_", gid="impulse_baseline")
        ranks = _coincidence_ranks(shapers)
        for shaper, name, rank in zip(shapers, labels, ranks):
            times = np.asarray(shaper.times)
            amps = np.asarray(shaper.amplitudes)
            xs = np.column_stack(
                [times, times, np.full_like(times, np.nan)]).ravel()
            ys = np.column_stack(
                [np.zeros_like(amps), amps, np.full_like(amps, np.nan)]).ravel()
            # Solid stems (coincident dashed stems look broken), drawn at
            # the true times; a marker shape and fill per shaper, drawn
            # above every stem, tells coincident impulses apart.
            index = sum(1 for line in axes.get_lines()
                        if not line.get_label().startswith("_"))
            stem, = axes.plot(xs, ys, *fmt, label="_nolegend_", **kwargs)
            # Markers in the stems' color, with the marker of fmt/kwargs
            # (else the rule's marker of this shaper).
            style = _impulse_marker(index)
            if stem.get_marker() not in ("None", "none", "", " ", None):
                style["marker"] = stem.get_marker()
            elif fmt:
                style["marker"] = "o"
            style.update({key: value for key, value in kwargs.items()
                          if key not in _LINE_ONLY})
            size = style.pop("markersize", style.pop("ms", None))
            size = plt.rcParams["lines.markersize"] if size is None \
                else size
            stem.set_marker("")
            # Where impulses coincide, a larger marker of this shaper
            # under the smaller ones drawn after it (concentric).
            for level in np.unique(rank[rank > 0]):
                at = rank == level
                ring, = axes.plot(
                    times[at], amps[at], linestyle="none",
                    color=stem.get_color(), label="_nolegend_",
                    markersize=size + _MARKER_STEP * level, **style)
                ring.set_zorder(stem.get_zorder() + 0.5)
            marks, = axes.plot(
                times, amps, linestyle="none", color=stem.get_color(),
                label=name, markersize=size, **style)
            marks.set_zorder(stem.get_zorder() + 0.5)
            lines[0, 0] += [stem, marks]
        axes.set_xlabel("Time [s]")
        axes.set_ylabel("Amplitude")
        axes.grid(True)
        legends = np.full((1, 1), None, dtype=object)
        legends[0, 0] = _legend(axes, legend_loc)
        _set_title(fig, title, "Impulse sequence of ", labels, "", created,
                   ax)
    return ct.ControlPlot(lines, axs, fig, legend=legends)


# -- residual vibration --------------------------------------------------------
def residual_vibration_plot(data, *fmt, normalized=False, percent=True,
                            vtol=None, Hz=False, ax=None, label=None,
                            title=None, legend_loc=None, rcParams=None,
                            **kwargs):
    r"""Plot the classic residual vibration ratio against mode frequency.

    Draws a :func:`~control_shapers.residual_vibration_response`: ``V(w,
    zeta)`` of each shaper over a range of undamped natural frequencies
    ``w`` at fixed damping ratio ``zeta``.

    Parameters
    ----------
    data : ResidualVibrationResponse
        The result of :func:`~control_shapers.residual_vibration_response`.
    *fmt : str, optional
        Matplotlib format string.
    normalized : bool
        If True, the x axis is the frequency ratio ``w / wn`` (``wn`` the
        response's nominal frequency).
    percent : bool
        If True (default), plot ``100 V`` in percent; else the ratio.
    vtol : float, optional
        Tolerable vibration ratio in (0, 1); drawn as a dashed black
        horizontal line labelled "tolerance 5 %" (or the ratio) in the
        legend; not in ``lines``.
    Hz : bool
        Display only, as in python-control: if True the x axis shows
        :math:`\omega / (2\pi)` labelled "Undamped natural frequency [Hz]"; the
        response's frequencies are rad/s either way.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (see :func:`impulse_plot`).
    label : str or list of str, optional
        Legend labels, one per shaper; default the shapers' names.
    title : str or False, optional
        Figure title; default "Residual vibration of <names>" plus the
        damping ratio if > 0 (only when `ax` is not given); False for
        none.
    legend_loc : str or int or False, optional
        Legend location (matplotlib ``loc``, or 'outside'); default the
        first corner that covers no data, shown for more than one entry.
    rcParams : dict, optional
        Matplotlib rc parameters; default
        ``ct.config.defaults['ctrlplot.rcParams']``.
    **kwargs
        Passed to ``matplotlib.axes.Axes.plot``.

    Returns
    -------
    control.ControlPlot
        ``lines[0, 0]`` lists one ``Line2D`` per shaper.

    Examples
    --------
    >>> import control_shapers as cs
    >>> zv = cs.Shaper([0.5, 0.5], [0, 3.14159265], name='ZV')
    >>> resp = cs.residual_vibration_response(zv, 1.0)
    >>> cplt = cs.residual_vibration_plot(resp, vtol=0.05)
    >>> cplt.axes[0, 0].get_ylabel()
    'Residual vibration [%]'
    >>> hz = resp.plot(Hz=True)                 # omega stays in rad/s
    >>> hz.axes[0, 0].get_xlabel()
    'Undamped natural frequency [Hz]'
    """
    if not isinstance(data, ResidualVibrationResponse):
        raise TypeError("data must be a ResidualVibrationResponse (from "
                        "residual_vibration_response), got "
                        f"{type(data).__name__}")
    _validate.boolean(Hz, "Hz")
    if vtol is not None:
        vtol = _validate.tolerance(vtol)
    labels = _labels(label, data.labels)
    scale = 100.0 if percent else 1.0
    omega = data.omega
    x = omega / data.wn if normalized else omega / (2 * np.pi) if Hz \
        else omega
    unit = "Hz" if Hz else "rad/s"

    _check_legend_loc(legend_loc)
    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created = _get_axes(ax, (1, 1))
        axes = axs[0, 0]
        lines = _lines_array((1, 1))
        for values, name in zip(data.values, labels):
            lines[0, 0] += axes.plot(x, scale * values, *fmt, label=name,
                                     **_cycle(axes, fmt, kwargs), **kwargs)
        if vtol is not None and not any(
                line.get_gid() == "vtol" for line in axes.get_lines()):
            axes.axhline(scale * vtol, color="k", linestyle=(0, (6, 3)),
                         linewidth=0.9, gid="vtol",
                         label=(f"tolerance {100 * vtol:g} %" if percent
                                else f"tolerance {vtol:g}"))
        axes.set_xlabel(r"Normalized frequency $\omega/\omega_n$"
                        if normalized else
                        f"Undamped natural frequency [{unit}]")
        axes.set_ylabel("Residual vibration [%]" if percent
                        else "Residual vibration ratio")
        axes.grid(True)
        legends = np.full((1, 1), None, dtype=object)
        legends[0, 0] = _legend(axes, legend_loc)
        suffix = f" ($\\zeta$ = {data.zeta:g})" if data.zeta > 0 else ""
        _set_title(fig, title, "Residual vibration of ", labels, suffix,
                   created, ax)
    return ct.ControlPlot(lines, axs, fig, legend=legends)


# -- control profiles ------------------------------------------------------------
def profile_plot(data, *fmt, ax=None, label=None, title=None,
                 legend_loc=None, rcParams=None, **kwargs):
    r"""Control profiles over time, as in the paper's Figs. 5 and 8.

    Draws a :func:`~control_shapers.profile_response`: each profile as
    the staircase :math:`u(t) = \sum_i A_i H(t - T_i)` of its steps (the
    shaped unit step of a time-delay filter, or a bang-bang profile).

    Parameters
    ----------
    data : ProfileResponse
        The result of :func:`~control_shapers.profile_response`.
    *fmt : str, optional
        Matplotlib format string.
    ax, label, title, legend_loc, rcParams
        As for :func:`impulse_plot`; default title "Control profile of
        <names>".
    **kwargs
        Passed to ``Axes.plot``.

    Returns
    -------
    control.ControlPlot
        ``lines[0, 0]`` holds one ``Line2D`` (steps-post) per profile.

    Examples
    --------
    >>> import control_shapers as cs
    >>> cplt = cs.profile_plot(cs.profile_response(cs.ZVD(1.0, 0.1)))
    >>> cplt.axes[0, 0].get_ylabel()
    'Command u (normalised)'
    """
    if not isinstance(data, ProfileResponse):
        raise TypeError("data must be a ProfileResponse (from "
                        f"profile_response), got {type(data).__name__}")
    labels = _labels(label, data.labels)
    _check_legend_loc(legend_loc)
    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created = _get_axes(ax, (1, 1))
        axes = axs[0, 0]
        lines = _lines_array((1, 1))
        for t, u, name in zip(data.timepts, data.levels, labels):
            line, = axes.plot(t, u, *fmt, drawstyle="steps-post", label=name,
                              **_cycle(axes, fmt, kwargs), **kwargs)
            lines[0, 0].append(line)
        axes.set_xlabel("Time [s]")
        axes.set_ylabel(COMMAND_LABEL)
        _include_zero(axes)
        axes.grid(True)
        legends = np.full((1, 1), None, dtype=object)
        legends[0, 0] = _legend(axes, legend_loc)
        _set_title(fig, title, "Control profile of ", labels, "", created, ax)
    return ct.ControlPlot(lines, axs, fig, legend=legends)
