"""Plots of responses: shaped time responses, and the residual energy or
vibration of designs across the uncertain parameters.

:func:`shaped_response_plot` draws the ``ct.TimeResponseData`` of
:func:`~control_shapers.shaped_response`; :func:`residual_response_plot`
draws a :func:`~control_shapers.residual_response`.
"""

import re

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import MaxNLocator

from .. import _validate
from ..residual.response import ResidualResponse
from ._axes import (
    ENERGY_LABEL,
    _as_list,
    _check_legend_loc,
    _cycle,
    _fit_suptitle,
    _get_axes,
    _include_zero,
    _labels,
    _legend,
    _lines_array,
    _merge_titles,
    _param_labels,
    _rc,
    _response_axes,
    _response_names,
    _set_title,
    _suptitle_text,
)

__all__ = ["shaped_response_plot", "residual_response_plot"]


# -- shaped time responses ---------------------------------------------------
def shaped_response_plot(responses, *fmt, ax=None, label=None, title=None,
                         legend_loc=None, output=0, input=0,
                         plot_inputs=None, rcParams=None, **kwargs):
    """Overlay shaped responses: output above, shaped command below.

    Parameters
    ----------
    responses : control.TimeResponseData or list of them
        Responses, typically of :func:`~control_shapers.shaped_response`
        for one plant and several shapers.
    *fmt : str, optional
        Matplotlib format string for every trace.
    ax : matplotlib.axes.Axes or array of 2 Axes, optional
        One Axes: the outputs only, overlaid there.  Two Axes: the outputs
        and the commands.  Default: the current figure if it has the
        number of axes needed, else a new figure.
    label : str or list of str, optional
        Legend labels, one per response.  Default: the shaper's name
        (attribute ``shaper`` set by ``shaped_response``; the names joined
        by " / " for per-input shapers), else the response's ``sysname``.
    title : str or False, optional
        Figure title; default from the responses' titles (e.g. "Shaped
        response of P with ZV, ZVD"), wrapped to the figure's width, only
        when `ax` is not given; False for none.
    legend_loc : str or int or False, optional
        Legend location in the output axes (matplotlib ``loc``, or
        'outside'); default the first corner that covers no data, shown
        for more than one response.
    output, input : int or str
        Output and input (index or label) to draw.
    plot_inputs : bool, optional
        Draw the shaped command in a second axes.  Default: True, unless
        `ax` is a single Axes.
    rcParams : dict, optional
        Matplotlib rc parameters; default
        ``ct.config.defaults['ctrlplot.rcParams']``.
    **kwargs
        Passed to ``matplotlib.axes.Axes.plot``.

    Returns
    -------
    control.ControlPlot
        ``lines`` has shape (2, 1): ``lines[0, 0]`` the outputs,
        ``lines[1, 0]`` the commands (drawn as staircases, held from each
        sample to the next), one ``Line2D`` per response; shape (1, 1)
        (outputs only) for a single Axes or ``plot_inputs=False``.  Time
        in seconds on the shared x axis.

    Examples
    --------
    >>> import numpy as np
    >>> import control as ct
    >>> import matplotlib.pyplot as plt
    >>> import control_shapers as cs
    >>> plant = ct.tf([1], [1, 0.2, 1], name='P')
    >>> zv = cs.Shaper([0.5, 0.5], [0, np.pi], name='ZV')
    >>> cplt = cs.shaped_response_plot(cs.shaped_response(plant, zv))
    >>> cplt.lines.shape
    (2, 1)
    >>> fig, ax = plt.subplots()
    >>> one = cs.shaped_response_plot(cs.shaped_response(plant, zv), ax=ax)
    >>> one.lines.shape
    (1, 1)
    """
    responses = _as_list(responses, ct.TimeResponseData, "responses")
    for resp in responses:
        if resp.ntraces > 1:
            raise ValueError("responses must hold a single trace each")
        if resp.u is None:
            raise ValueError("responses must record their inputs")
    labels = _labels(label, _response_names(responses))

    _check_legend_loc(legend_loc)
    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created, with_inputs = _response_axes(ax, plot_inputs)
        lines = _lines_array(axs.shape)
        ylabels = [None, None]
        for resp, name in zip(responses, labels):
            i = _validate.channel(output, resp.output_labels, "output")
            j = _validate.channel(input, resp.input_labels, "input")
            t = np.asarray(resp.t)
            y = np.asarray(resp.y).reshape(resp.noutputs, -1)[i]
            style = _cycle(axs[0, 0], fmt, kwargs)
            out, = axs[0, 0].plot(t, y, *fmt, label=name, **style, **kwargs)
            lines[0, 0].append(out)
            ylabels = [_signal_label(resp.output_labels, i),
                       _signal_label(resp.input_labels, j)]
            if not with_inputs:
                continue
            u = np.asarray(resp.u).reshape(resp.ninputs, -1)[j]
            cmd, = axs[1, 0].plot(t, u, *fmt, label=name, **style, **kwargs)
            cmd.set_color(out.get_color())
            if "drawstyle" not in kwargs and "ds" not in kwargs:
                cmd.set_drawstyle("steps-post")
            lines[1, 0].append(cmd)
        axs[0, 0].set_ylabel(" ".join(["Output"] + ylabels[:1]).strip())
        if with_inputs:
            axs[1, 0].set_ylabel(
                " ".join(["Shaped command"] + ylabels[1:]).strip())
            _include_zero(axs[1, 0])
        axs[-1, 0].set_xlabel("Time [s]")
        for axes in axs[:, 0]:
            axes.grid(True)
        legends = np.full(axs.shape, None, dtype=object)
        legends[0, 0] = _legend(axs[0, 0], legend_loc)
        if title is False:
            pass
        elif title is not None:
            _fit_suptitle(fig, str(title))
        elif ax is None:
            old = None if created else _suptitle_text(fig)
            merged = _merge_titles(
                ([old] if old else []) + [r.title for r in responses])
            if merged:
                _fit_suptitle(fig, merged)
    return ct.ControlPlot(lines, axs, fig, legend=legends)


# -- residual energy against the uncertain parameters ---------------------------
def residual_response_plot(data, *fmt, percent=True, param_labels=None,
                           ax=None, label=None, title=None, legend_loc=None,
                           rcParams=None, **kwargs):
    """Residual energy (or vibration) against the uncertain parameter.

    The paper's Figs. 3, 4, 6 and 7: one curve per design over the
    uncertain range for one parameter; for two parameters, one filled
    contour map per design (the worst value marked).

    Parameters
    ----------
    data : ResidualResponse
        The result of :func:`~control_shapers.residual_response`: the
        residual energy ``F`` or the residual vibration ratio of designs
        over the samples of one or two uncertain parameters.
    *fmt : str, optional
        Matplotlib format string (one parameter only).
    percent : bool
        Show a residual vibration ratio in percent.
    param_labels : dict or sequence of str, optional
        Axis labels of the parameters, with units, e.g. ``{'k': 'stiffness
        k [N/m]'}`` (a dict keyed by parameter name, missing names keep
        the name) or one label per parameter.  Default: the names.
    ax : matplotlib.axes.Axes or array of Axes, optional
        Axes to draw into (one per design for two parameters).
    label : str or list of str, optional
        Legend labels (default: the design names).
    title : str or False, optional
        Figure title; default "Residual energy of <names>".
    legend_loc : str or int or False, optional
        Legend location (matplotlib ``loc``, or 'outside'); default the
        first corner that covers no data.
    rcParams : dict, optional
        Matplotlib rc parameters.
    **kwargs
        Passed to ``Axes.plot`` (one parameter) or ``Axes.contourf``.

    Returns
    -------
    control.ControlPlot
        One parameter: ``lines[0, 0]`` holds one ``Line2D`` per design.
        Two parameters: one axes per design, ``lines[0, j]`` empty, and the
        contour sets in ``cplt.contours``.

    Raises
    ------
    TypeError
        If `data` is not a ResidualResponse.
    ValueError
        For data of more than two parameters, or two parameters not on a
        tensor grid.

    Examples
    --------
    >>> import control_shapers as cs
    >>> from control_shapers import paper
    >>> plant = paper.spring_mass_dashpot()
    >>> resp = cs.residual_response([cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)],
    ...                             plant)
    >>> cplt = cs.residual_response_plot(
    ...     resp, param_labels={'k': 'stiffness k [N/m]'})
    >>> cplt.axes[0, 0].get_xlabel()
    'stiffness k [N/m]'
    """
    if not isinstance(data, ResidualResponse):
        raise TypeError("data must be a ResidualResponse (from "
                        f"residual_response), got {type(data).__name__}")
    labels = _labels(label, data.labels)
    scale = 100.0 if data.kind == "vibration" and percent else 1.0
    ylabel = (ENERGY_LABEL if data.kind == "energy" else
              "Residual vibration" + (" [%]" if percent else " ratio"))
    nparams = len(data.param_names)
    if nparams > 2:
        raise ValueError(
            "residual_response_plot draws one or two parameters; the data "
            f"has {nparams} ({', '.join(data.param_names)})")
    xlabels = _param_labels(param_labels, data.param_names)
    _check_legend_loc(legend_loc)
    rc = _rc(rcParams)
    with plt.rc_context(rc):
        if nparams == 1:
            fig, axs, created = _get_axes(ax, (1, 1))
            axes = axs[0, 0]
            lines = _lines_array((1, 1))
            p = data.params[:, 0]
            order = np.argsort(p, kind="stable")
            for values, name in zip(data.values, labels):
                line, = axes.plot(p[order], scale * values[order], *fmt,
                                  label=name, **_cycle(axes, fmt, kwargs),
                                  **kwargs)
                lines[0, 0].append(line)
            axes.set_xlabel(xlabels[0])
            axes.set_ylabel(ylabel)
            axes.grid(True)
            legends = np.full((1, 1), None, dtype=object)
            legends[0, 0] = _legend(axes, legend_loc)
            cplt_contours = []
        elif nparams == 2 and len(data.shape) == 2:
            ndesigns = len(labels)
            fig, axs, created = _get_axes(ax, (1, ndesigns))
            lines = _lines_array((1, ndesigns))
            n0, n1 = data.shape
            P0 = data.params[:, 0].reshape(n0, n1)
            P1 = data.params[:, 1].reshape(n0, n1)
            cplt_contours = []
            # One colour scale for every panel: equal colours, equal values.
            top = float(np.max(scale * np.asarray(data.values)))
            if not np.isfinite(top) or top <= 0.0:
                top = 1.0
            kwargs.setdefault("levels", MaxNLocator(10).tick_values(0.0, top))
            for j, (values, name) in enumerate(zip(data.values, labels)):
                axes = axs[0, j]
                cs_ = axes.contourf(P0, P1, scale * values.reshape(n0, n1),
                                    **kwargs)
                worst = int(np.argmax(values))
                # Not clipped: the worst point is often a corner of the box.
                mark, = axes.plot(data.params[worst, 0],
                                  data.params[worst, 1], "X", color="white",
                                  markeredgecolor="black", markersize=11,
                                  markeredgewidth=1.2, clip_on=False,
                                  zorder=5,
                                  label=f"worst {scale * values[worst]:.3g}")
                lines[0, j].append(mark)
                axes.set_title(f"{name}: worst {scale * values[worst]:.3g}",
                               fontsize="large")
                axes.set_xlabel(xlabels[0])
                axes.set_ylabel(xlabels[1])
                cplt_contours.append(cs_)
            fig.colorbar(cplt_contours[0], ax=list(axs.flat), label=ylabel)
            legends = np.full((1, ndesigns), None, dtype=object)
        else:
            raise ValueError("residual_response_plot draws one parameter, or two on "
                             "a tensor grid (residual_response with num=)")
        what = "Residual energy of " if data.kind == "energy" else \
            "Residual vibration of "
        _set_title(fig, title, what, labels, "", created, ax)
    cplt = ct.ControlPlot(lines, axs, fig, legend=legends)
    cplt.contours = cplt_contours
    return cplt


def _signal_label(labels, index):
    """The name of signal `index` in an axis label: the plant's own name
    for it, its index among several for python-control's generic names
    (``y[0]``, ``u[1]``), nothing for the one signal of such a plant."""
    label = labels[index]
    if re.fullmatch(r"[a-z]\[\d+\]", label):
        return str(index) if len(labels) > 1 else ""
    return label
