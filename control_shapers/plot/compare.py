"""The calibration chart of a shaper comparison (drawing only).

:func:`compare_shapers_plot` draws a :class:`~control_shapers.ShaperComparison`
computed by :func:`~control_shapers.compare_shapers`.  Frequencies are
undamped natural frequencies in rad/s; ``Hz=True`` only relabels the axis.
"""

import re

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FuncFormatter

from .. import _validate
from ..design.compare import ShaperComparison
from ._axes import (
    _check_legend_loc,
    _get_axes,
    _labels,
    _legend,
    _lines_array,
    _rc,
)

__all__ = ["compare_shapers_plot"]


# -- the calibration chart --------------------------------------------------------
_STYLES = ["--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (8, 2)),
           (0, (1, 1)), (0, (3, 1, 1, 1))]
_MARKERS = ["o", "s", "^", "v", "D", "x", "P", "*"]
_GREYS = ["0.45", "0.6", "0.3", "0.55", "0.4", "0.65", "0.35"]


_NOTE_PAD = 4.0     # pixels kept between two band names


def _mantissa(value):
    return round(value / 10 ** np.floor(np.log10(value) + 1e-9))


def _tick_label(value, pos=None):
    return f"{value:g}" if value > 0 else ""


def _measured_name(data):
    """Legend entry of the measured curve: an FRD's own name, else
    'measured'."""
    name = getattr(data, "name", None)
    # ct.frd(sys, omega) names the FRD after sys with python-control's
    # suffix of a sampled system: the reader knows the plant's name.
    suffix = ct.config.defaults.get("iosys.sampled_system_name_suffix",
                                    "$sampled")
    if name and suffix and name.endswith(suffix) and name != suffix:
        name = name[:-len(suffix)]
    if not name or re.fullmatch(r"sys\[\d+\]", name):
        return "measured"
    return name


def _measured(data):
    """(omega, magnitude, ylabel, yscale) of `data` for the top axes."""
    if isinstance(data, ct.FrequencyResponseData):
        if data.ninputs != 1 or data.noutputs != 1:
            raise ct.ControlMIMONotImplemented(
                "data must be a SISO FrequencyResponseData")
        return (np.asarray(data.omega, dtype=float),
                np.abs(data(1j * np.asarray(data.omega, dtype=float))),
                "Magnitude [output/input]", "log")
    try:
        omega, psd = data
    except (TypeError, ValueError):
        raise TypeError("data must be a control.FrequencyResponseData or a "
                        "pair (omega, psd)") from None
    omega = _validate.frequency_array(omega, "data[0] (omega)").reshape(-1)
    psd = _validate.real_array(psd, "data[1] (psd)").reshape(-1)
    if not np.all(np.isfinite(psd)):
        raise ValueError("data: the psd (data[1]) must be finite, got "
                         f"{int(np.sum(~np.isfinite(psd)))} non-finite "
                         "value(s)")
    if psd.size != omega.size:
        raise ct.ControlDimension(f"data: omega has {omega.size} points, psd "
                                  f"{psd.size}")
    return omega, psd, "Power spectral density [unit\u00b2 s/rad]", "log"


def compare_shapers_plot(result, *, data=None, ax=None, Hz=False, label=None,
                         title=None, legend_loc=None, rcParams=None):
    """Calibration chart of a shaper comparison.

    With `data`, the top axes show the measured frequency response or
    spectrum; every axes shades the modes' bands (the estimate as a
    dotted line).  The bottom (or only) axes show each candidate's
    residual vibration in percent against the undamped natural frequency,
    the tolerance band ``V <= vtol`` and the recommended candidate as a
    thick black line; the others are grey with distinct line styles and
    markers.

    Parameters
    ----------
    result : ShaperComparison
        From :func:`compare_shapers`.
    data : control.FrequencyResponseData or (omega, psd), optional
        The measurement: a SISO frequency response (its magnitude is
        drawn) or a power spectrum at frequencies `omega` (rad/s).
    ax : matplotlib axes or array of axes, optional
        Two axes with `data`, one without.  Default: a new figure.
    Hz : bool, optional
        Label the frequency axis in hertz (the inputs stay in rad/s).
    label : list of str, optional
        Legend entry of each candidate (default: its name, duration and
        worst residual vibration).
    title : str or False, optional
        Figure title; default ``'Shaper comparison'`` on a new figure (none
        with `ax`); False for none.
    legend_loc : str, int or False, optional
        The candidates' legend.  Default (None or ``'outside'``): right of
        the axes; a matplotlib location puts it inside; False: no legend
        at all.  The measured curve's legend (with `data`) always goes to
        a corner that covers no data and no band name.
    rcParams : dict, optional
        Matplotlib parameters; default
        ``ct.config.defaults['ctrlplot.rcParams']``.

    Returns
    -------
    control.ControlPlot
        ``lines[-1, 0]`` holds one line per candidate (in the result's
        order), ``lines[0, 0]`` the measured line with `data`.

    Examples
    --------
    >>> from control_shapers.design.compare import compare_shapers
    >>> result = compare_shapers([((1.6, 2.4), 0.02)], ['ZV', 'EI'])
    >>> cplt = result.plot()
    >>> cplt.axes[-1, 0].get_ylabel()
    'Residual vibration [%]'
    """
    if not isinstance(result, ShaperComparison):
        raise TypeError("result must be a ShaperComparison (from "
                        "compare_shapers)")
    if label is not None:
        label = _labels(label, [row.name for row in result.rows])
    _check_legend_loc(legend_loc)
    measured = None if data is None else _measured(data)
    nrows = 1 if measured is None else 2
    scale = 1 / (2 * np.pi) if Hz else 1.0
    unit = "Hz" if Hz else "rad/s"
    with plt.rc_context(_rc(rcParams)):
        fig, axs = _axes(ax, nrows)
        lines = _lines_array((nrows, 1))
        _shade_bands(axs, result.modes, scale, unit)
        if measured is not None:
            w, y, ylabel, yscale = measured
            top = axs[0, 0]
            lines[0, 0] = top.plot(w * scale, y, color="0.2", lw=1.0,
                                   label=_measured_name(data))
            top.set_yscale(yscale)
            top.set_ylabel(ylabel)
        bottom = axs[-1, 0]
        _tolerance_band(bottom, 100 * result.vtol)
        lines[-1, 0] = _candidate_curves(bottom, result, scale, label)
        bottom.set_ylabel("Residual vibration [%]")
        bottom.set_xlabel(f"Frequency [{unit}]")
        legends = np.full((nrows, 1), None, dtype=object)
        # Right of the axes by default (never under them): the entries
        # are long and the curves fill the chart.
        outside = legend_loc in (None, "outside")
        legends[-1, 0] = _legend(bottom, "outside" if outside else legend_loc,
                                 under=False, fontsize="small",
                                 frameon=not outside)
        if measured is not None and legend_loc is not False:
            # The one entry of the measured curve, in a corner off it and
            # off the bands' names (legend_loc places the candidates').
            legends[0, 0] = _legend(axs[0, 0], "auto", fontsize="small")
        if title is not False and (title is not None or ax is None):
            fig.suptitle("Shaper comparison" if title is None else str(title))
        _name_bands(axs[0, 0], result.modes, scale, unit)
    return ct.ControlPlot(lines, axs, fig, legend=legends)


def _axes(ax, nrows):
    """The figure and an (nrows, 1) array of axes: new (always, sized
    for the chart), or `ax`."""
    if ax is None:
        fig = plt.figure(figsize=(9.0, 3.2 + 2.3 * nrows))
        axs = fig.subplots(nrows, 1, sharex=True, squeeze=False)
        fig.set_layout_engine("constrained")
        return fig, axs
    return _get_axes(ax, (nrows, 1))[:2]


def _shade_bands(axs, modes, scale, unit):
    """Shade each mode's band on every axes (the estimate dotted), with
    plain-number log ticks."""
    for a in axs[:, 0]:
        for mode in modes:
            a.axvspan(mode.wn_interval[0] * scale, mode.wn_interval[1] * scale,
                      color="tab:blue", alpha=0.12, lw=0, label="_nolegend_")
            a.axvline(mode.wn * scale, color="tab:blue", lw=0.8, ls=":",
                      label="_nolegend_")
        a.set_xscale("log")
        # Plain numbers on the log axis, minor labels at 2 and 5 times a
        # power of ten (less than two decades are common here).
        a.xaxis.set_major_formatter(FuncFormatter(_tick_label))
        a.xaxis.set_minor_formatter(FuncFormatter(
            lambda v, _: _tick_label(v) if _mantissa(v) in (2, 5) else ""))
        a.grid(True, which="both", alpha=0.3)


def _name_bands(ax, modes, scale, unit):
    """Name each band above the top axes, over its estimate, where no
    curve passes; a name that would overlap the previous one goes a line
    higher."""
    get_renderer = getattr(ax.figure.canvas, "get_renderer", None)
    renderer = None if get_renderer is None else get_renderer()
    if renderer is not None and len(modes) > 1:
        # The layout first: the names' overlap is in display pixels (one
        # name overlaps none).
        ax.figure.draw_without_rendering()
    placed = []
    for i, mode in enumerate(modes):
        # The API's 0-based mode index, as in wn0, wn1 of a plant.
        note = ax.annotate(f"mode {i}: {mode.wn * scale:.3g} {unit}",
                           (mode.wn * scale, 1.0),
                           xycoords=("data", "axes fraction"), xytext=(0, 2),
                           textcoords="offset points", ha="center",
                           va="bottom", fontsize="small", color="tab:blue",
                           annotation_clip=False)
        if renderer is None or len(modes) < 2:
            continue
        rise = 2.0
        box = note.get_window_extent(renderer).padded(_NOTE_PAD)
        while any(box.overlaps(other) for other in placed):
            rise += note.get_fontsize() * 1.2
            note.set_position((0, rise))
            box = note.get_window_extent(renderer).padded(_NOTE_PAD)
        placed.append(box)


def _tolerance_band(ax, pct):
    ax.axhspan(0, pct, color="tab:green", alpha=0.15, lw=0,
               label="_nolegend_")
    ax.axhline(pct, color="tab:green", lw=1.0, label="_nolegend_")
    ax.annotate(f"vtol = {pct:g} %", (0.005, pct),
                xycoords=("axes fraction", "data"), xytext=(2, 2),
                textcoords="offset points", color="tab:green",
                fontsize="small", va="bottom")


def _candidate_curves(ax, result, scale, label):
    """One residual-vibration curve per candidate: the recommended one
    thick and black, the others grey with distinct styles and markers."""
    x = result.omega * scale
    lines, other = [], 0
    for k, (row, curve) in enumerate(zip(result.rows, result.curves)):
        tag = (f"{row.name}: {row.duration:.3g} s, "
               f"worst {100 * row.worst_vibration:.3g} %")
        if row is result.recommended:
            tag += " (recommended)"
            style = {"color": "black", "lw": 2.6, "ls": "-", "zorder": 5}
        else:
            style = {"color": _GREYS[other % len(_GREYS)], "lw": 1.3,
                     "ls": _STYLES[other % len(_STYLES)],
                     "marker": _MARKERS[other % len(_MARKERS)],
                     "markersize": 4, "markevery": (other * 7, 60)}
            other += 1
        style["label"] = tag if label is None else label[k]
        lines.extend(ax.plot(x, 100 * curve, **style))
    # Zoom on the region that decides (a few times vtol); curves above
    # are clipped.
    pct = 100 * result.vtol
    peak = 100 * float(np.max(result.curves, initial=0.0))
    ax.set_ylim(0, min(peak * 1.05, max(6 * pct, 25.0), 105.0))
    ax.set_xlim(x[0], x[-1])
    return lines

