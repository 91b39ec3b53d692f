"""Plots of shapers and shaped responses, returning ``ct.ControlPlot``.

Drawing only: the numbers come from :class:`~control_shapers.Shaper`
(:meth:`~control_shapers.Shaper.residual_vibration`) and
:func:`~control_shapers.shaped_response`.  The functions follow
python-control's plotting conventions: ``name_plot(data, *fmt, ax=None,
label=None, title=None, legend_loc=None, **kwargs)``, axis labels with
units, legend labels from object names, a default figure title (suptitle)
that ``title=False`` suppresses, fonts from
``ct.config.defaults['ctrlplot.rcParams']`` (or ``rcParams=``), and a
``ct.ControlPlot`` result whose ``lines`` is an array (one entry per
axes) of lists of ``matplotlib.lines.Line2D``.

Without `ax`, a function draws into the current figure if it has the
number of axes it needs (so that successive calls overlay, as in
python-control), into a new figure otherwise.  Extra keyword arguments go
to ``matplotlib.axes.Axes.plot``.

Frequencies are always given in rad/s; ``Hz=True`` only changes the axis
(values divided by 2 pi, label in Hz), as in python-control.  Curves cycle
line styles with the colours (and add sparse markers past four curves),
unless a format string or a style keyword is given, so that they stay
distinguishable in greyscale.  The default legend (``legend_loc=None``)
goes to the first corner of the axes that covers no drawn data, else
outside the axes on the right (``legend_loc='outside'``).
"""


import control as ct
import matplotlib.pyplot as plt
import numpy as np

from .. import _validate
from ..plants.uncertain import UncertainPlant
from ..residual.response import ResidualResponse, residual_response
from ..shapers.shaper import Shaper, _as_steps
from ..validation.analysis import MonteCarloResult
from ..validation.simulate import _channel
from ._axes import (
    _LINESTYLES,
    _MARKERS,
    _STYLE_KEYS,
    _as_list,
    _cycle,
    _fit_suptitle,
    _get_axes,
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
    _time_range,
)

__all__ = ["impulse_plot", "residual_vibration_plot", "shaped_response_plot",
           "residual_response_plot", "profile_plot", "monte_carlo_plot"]

_OMEGA_LIMITS = (0.25, 2.0)     # default frequency range, times wn
_OMEGA_NUM = 500                # default number of frequencies
# Keywords of impulse_plot that style the stems only (the markers get
# their own line style and the stems' color).
_LINE_ONLY = {"linestyle", "ls", "color", "c", "marker", "drawstyle", "ds",
              "dashes", "linewidth", "lw"}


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
    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created = _get_axes(ax, (1, 1))
        axes = axs[0, 0]
        lines = _lines_array((1, 1))
        if not any(line.get_gid() == "impulse_baseline"
                   for line in axes.get_lines()):
            axes.axhline(0.0, color="0.4", linewidth=0.8,
                         label="_nolegend_", gid="impulse_baseline")
        for shaper, name in zip(shapers, labels):
            times = np.asarray(shaper.times)
            amps = np.asarray(shaper.amplitudes)
            xs = np.column_stack(
                [times, times, np.full_like(times, np.nan)]).ravel()
            ys = np.column_stack(
                [np.zeros_like(amps), amps, np.full_like(amps, np.nan)]).ravel()
            # Solid stems (coincident dashed stems look broken); the
            # markers tell the shapers apart without colour.
            index = sum(1 for line in axes.get_lines()
                        if not line.get_label().startswith("_"))
            stem, = axes.plot(xs, ys, *fmt, label="_nolegend_", **kwargs)
            # Markers in the stems' color, with the marker of fmt/kwargs
            # (else one marker shape per shaper).
            marker = stem.get_marker()
            if marker in ("None", "none", "", " ", None):
                marker = "o" if fmt else _MARKERS[index % len(_MARKERS)]
            stem.set_marker("")
            marks, = axes.plot(
                times, amps, linestyle="none", marker=marker,
                color=stem.get_color(), label=name,
                **{key: value for key, value in kwargs.items()
                   if key not in _LINE_ONLY})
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
def residual_vibration_plot(shapers, wn, zeta=0.0, *fmt, omega=None,
                            omega_limits=None, omega_num=None,
                            normalized=False, percent=True, vtol=None,
                            Hz=False, ax=None, label=None, title=None,
                            legend_loc=None, rcParams=None, **kwargs):
    """Plot the classic residual vibration ratio against mode frequency.

    Draws ``V(w, zeta)`` of :meth:`Shaper.residual_vibration
    <control_shapers.Shaper.residual_vibration>` for the mode
    ``w**2 / (s**2 + 2 zeta w s + w**2)`` over a range of undamped natural
    frequencies ``w`` at fixed damping ratio `zeta`.

    Parameters
    ----------
    shapers : Shaper or list of Shaper
        The shapers; one line each.
    wn : float
        Nominal (modelled) undamped natural frequency in rad/s; it sets
        the default range and the scale of the normalized axis.
    zeta : float
        Damping ratio of the mode, in [0, 1), for every frequency.
    *fmt : str, optional
        Matplotlib format string.
    omega : array_like, optional
        Undamped natural frequencies to evaluate, rad/s.
    omega_limits : (float, float), optional
        Range of undamped natural frequencies, rad/s, default
        ``(0.25 wn, 2 wn)``; sampled linearly.
    omega_num : int, optional
        Number of frequencies in `omega_limits`, default 500.
    normalized : bool
        If True, the x axis is the frequency ratio ``w / wn``.
    percent : bool
        If True (default), plot ``100 V`` in percent; else the ratio.
    vtol : float, optional
        Tolerable vibration ratio in (0, 1); drawn as a dashed black
        horizontal line labelled "tolerance 5 %" (or the ratio) in the
        legend; not in ``lines``.
    Hz : bool
        Display only, as in python-control: if True the x axis shows
        ``w / (2 pi)`` labelled "Undamped natural frequency [Hz]".  `wn`,
        `omega` and `omega_limits` are rad/s either way.

        .. versionchanged:: 0.2
            `Hz` no longer reinterprets the inputs as hertz.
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

    Raises
    ------
    control.ControlArgument
        If `omega` is given together with `omega_limits` or `omega_num`.

    Examples
    --------
    >>> import control_shapers as cs
    >>> zv = cs.Shaper([0.5, 0.5], [0, 3.14159265], name='ZV')
    >>> cplt = cs.residual_vibration_plot(zv, 1.0, vtol=0.05)
    >>> cplt.axes[0, 0].get_ylabel()
    'Residual vibration [%]'
    >>> hz = cs.residual_vibration_plot(zv, 1.0, Hz=True)   # wn in rad/s
    >>> hz.axes[0, 0].get_xlabel()
    'Undamped natural frequency [Hz]'
    """
    shapers = _as_list(shapers, Shaper, "shapers")
    if isinstance(zeta, str):
        # residual_vibration_plot(shapers, wn, 'r--'): a format string.
        fmt, zeta = (zeta,) + fmt, 0.0
    wn = _validate.positive(wn, "wn")
    zeta = _validate.damping_ratio(zeta)
    if not isinstance(Hz, (bool, np.bool_)):
        raise TypeError(f"Hz must be True or False, got {Hz!r}")
    if omega is not None:
        if omega_limits is not None or omega_num is not None:
            raise ct.ControlArgument(
                "give either omega or omega_limits/omega_num, not both")
        omega = _validate.frequency_array(omega, "omega").reshape(-1)
    else:
        if omega_limits is None:
            low, high = _OMEGA_LIMITS[0] * wn, _OMEGA_LIMITS[1] * wn
        else:
            try:
                low, high = (float(x) for x in omega_limits)
            except (TypeError, ValueError):
                raise ValueError(
                    "omega_limits must be a pair (low, high) of frequencies"
                ) from None
            if not (0 < low < high < np.inf):
                raise ValueError(
                    f"omega_limits must satisfy 0 < low < high, got "
                    f"{omega_limits}")
        num = _OMEGA_NUM if omega_num is None else _validate.count(
            omega_num, "omega_num", minimum=2)
        omega = np.linspace(low, high, num)
    if vtol is not None:
        vtol = _validate.tolerance(vtol)
    names = [s.name or f"shaper[{k}]" for k, s in enumerate(shapers)]
    labels = _labels(label, names)
    scale = 100.0 if percent else 1.0
    # Hz is display only: omega stays rad/s for the computation.
    x = omega / wn if normalized else omega / (2 * np.pi) if Hz else omega
    unit = "Hz" if Hz else "rad/s"

    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created = _get_axes(ax, (1, 1))
        axes = axs[0, 0]
        lines = _lines_array((1, 1))
        for shaper, name in zip(shapers, labels):
            values = scale * shaper.residual_vibration(omega, zeta)
            lines[0, 0] += axes.plot(x, values, *fmt, label=name,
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
        suffix = f" (zeta = {zeta:g})" if zeta > 0 else ""
        _set_title(fig, title, "Residual vibration of ", labels, suffix,
                   created, ax)
    return ct.ControlPlot(lines, axs, fig, legend=legends)


# -- responses ---------------------------------------------------------------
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

    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created, with_inputs = _response_axes(ax, plot_inputs)
        lines = _lines_array(axs.shape)
        ylabels = [None, None]
        for resp, name in zip(responses, labels):
            i = _channel(output, resp.output_labels, "output")
            j = _channel(input, resp.input_labels, "input")
            t = np.asarray(resp.t)
            y = np.asarray(resp.y).reshape(resp.noutputs, -1)[i]
            style = _cycle(axs[0, 0], fmt, kwargs)
            out, = axs[0, 0].plot(t, y, *fmt, label=name, **style, **kwargs)
            lines[0, 0].append(out)
            ylabels = [resp.output_labels[i], resp.input_labels[j]]
            if not with_inputs:
                continue
            u = np.asarray(resp.u).reshape(resp.ninputs, -1)[j]
            cmd, = axs[1, 0].plot(t, u, *fmt, label=name, **style, **kwargs)
            cmd.set_color(out.get_color())
            if "drawstyle" not in kwargs and "ds" not in kwargs:
                cmd.set_drawstyle("steps-post")
            lines[1, 0].append(cmd)
        axs[0, 0].set_ylabel(f"Output {ylabels[0]}")
        if with_inputs:
            axs[1, 0].set_ylabel(f"Shaped command {ylabels[1]}")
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
def residual_response_plot(data, plant=None, *fmt, params=None, kind="energy",
                           percent=True, param_labels=None, ax=None,
                           label=None, title=None, legend_loc=None,
                           rcParams=None, **kwargs):
    """Residual energy (or vibration) against the uncertain parameter.

    The paper's Figs. 3, 4, 6 and 7: one curve per design over the
    uncertain range for one parameter; for two parameters, one filled
    contour map per design (the worst value marked).

    Parameters
    ----------
    data : ResidualResponse, or design(s)
        A :func:`~control_shapers.residual_response` result, or designs
        (shapers, bang-bang profiles, design results) to evaluate on
        `plant` (computed by :func:`~control_shapers.residual_response`).
    plant : UncertainPlant, optional
        Required when `data` holds designs.
    *fmt : str, optional
        Matplotlib format string (one parameter only).
    params : array_like, optional
        Parameter samples for designs (see ``residual_response``).
    kind : {'energy', 'vibration'}
        For designs: residual energy ``F`` or residual vibration ratio.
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
    ValueError
        For a plant or data of more than two parameters (checked before
        anything is computed), or two parameters not on a tensor grid.

    Examples
    --------
    >>> import control_shapers as cs
    >>> from control_shapers import paper
    >>> plant = paper.spring_mass_dashpot()
    >>> cplt = cs.residual_response_plot(
    ...     [cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)], plant,
    ...     param_labels={'k': 'stiffness k [N/m]'})
    >>> cplt.axes[0, 0].get_xlabel()
    'stiffness k [N/m]'
    """
    if isinstance(plant, str):
        # residual_response_plot(response, 'r--'): a format string, not a plant.
        fmt, plant = (plant,) + fmt, None
    if not isinstance(data, ResidualResponse):
        if plant is None:
            raise ct.ControlArgument("residual_response_plot of designs needs plant")
        # Refuse what cannot be drawn before computing it (61**4 points
        # for a four-parameter plant).
        if isinstance(plant, UncertainPlant) and plant.nparams > 2:
            raise ValueError(
                "residual_response_plot draws one or two parameters; the "
                f"plant has {plant.nparams} ({', '.join(plant.names)}): "
                "fix the others in the plant's builder, or plot "
                "residual_response(...).values yourself")
        data = residual_response(data, plant, params, kind=kind)
    elif plant is not None or params is not None:
        raise ct.ControlArgument(
            "plant and params are only for designs, not a ResidualResponse")
    labels = _labels(label, data.labels)
    scale = 100.0 if data.kind == "vibration" and percent else 1.0
    ylabel = ("Residual energy F" if data.kind == "energy" else
              "Residual vibration" + (" [%]" if percent else " ratio"))
    nparams = len(data.param_names)
    if nparams > 2:
        raise ValueError(
            "residual_response_plot draws one or two parameters; the data "
            f"has {nparams} ({', '.join(data.param_names)})")
    xlabels = _param_labels(param_labels, data.param_names)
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
            for j, (values, name) in enumerate(zip(data.values, labels)):
                axes = axs[0, j]
                cs_ = axes.contourf(P0, P1, scale * values.reshape(n0, n1),
                                    **kwargs)
                fig.colorbar(cs_, ax=axes, label=ylabel)
                worst = int(np.argmax(values))
                mark, = axes.plot(data.params[worst, 0],
                                  data.params[worst, 1], "kx",
                                  label=f"worst {scale * values[worst]:.3g}")
                lines[0, j].append(mark)
                axes.set_title(name)
                axes.set_xlabel(xlabels[0])
                axes.set_ylabel(xlabels[1])
                cplt_contours.append(cs_)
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


# -- control profiles ------------------------------------------------------------
def profile_plot(profiles, *fmt, timepts=None, ax=None, label=None,
                 title=None, legend_loc=None, rcParams=None, **kwargs):
    """Control profiles over time, as in the paper's Figs. 5 and 8.

    Each profile is drawn as the staircase ``u(t) = sum_i A_i H(t - T_i)``
    of its steps: the shaped unit step of a time-delay filter, or a
    bang-bang profile.

    Parameters
    ----------
    profiles : design or list of designs
        Shapers, bang-bang profiles (anything with ``to_shaper()``) or
        design results.
    *fmt : str, optional
        Matplotlib format string.
    timepts : array_like, optional
        Time range to show, seconds (only its first and last values are
        used, increasing and finite); default from 0 to 1.1 times the
        longest profile.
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
    >>> cplt = cs.profile_plot(cs.ZVD(1.0, 0.1))
    >>> cplt.axes[0, 0].get_ylabel()
    'Control u'
    """
    items = list(profiles) if isinstance(profiles, (list, tuple)) else \
        [profiles]
    if not items:
        raise ValueError("profiles must not be empty")
    steps = [_as_steps(p) for p in items]
    labels = _labels(label, [s.name or f"profile[{k}]"
                             for k, s in enumerate(steps)])
    if timepts is None:
        end = 1.1 * max(s.duration for s in steps) or 1.0
        start = 0.0
    else:
        start, end = _time_range(timepts)
    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created = _get_axes(ax, (1, 1))
        axes = axs[0, 0]
        lines = _lines_array((1, 1))
        for s, name in zip(steps, labels):
            times = np.asarray(s.times)
            inside = times[(times > start) & (times < end)]
            t = np.concatenate([[start], inside, [end]])
            # u(t) = sum of the amplitudes of the steps at or before t
            # (times sorted: a cumulative sum read at searchsorted).
            levels = np.concatenate([[0.0], np.cumsum(s.amplitudes)])
            u = levels[np.searchsorted(times, t, side="right")]
            line, = axes.plot(t, u, *fmt, drawstyle="steps-post", label=name,
                              **_cycle(axes, fmt, kwargs), **kwargs)
            lines[0, 0].append(line)
        axes.set_xlabel("Time [s]")
        axes.set_ylabel("Control u")
        axes.grid(True)
        legends = np.full((1, 1), None, dtype=object)
        legends[0, 0] = _legend(axes, legend_loc)
        _set_title(fig, title, "Control profile of ", labels, "", created, ax)
    return ct.ControlPlot(lines, axs, fig, legend=legends)


# -- Monte Carlo distributions ---------------------------------------------------
def monte_carlo_plot(result, *fmt, kind="ecdf", bins=50, ax=None, label=None,
                     title=None, legend_loc=None, rcParams=None, **kwargs):
    """Plot the residual-energy distributions of a Monte Carlo analysis.

    Parameters
    ----------
    result : MonteCarloResult
        The result of :func:`~control_shapers.monte_carlo`.
    *fmt : str, optional
        Matplotlib format string (ECDF lines only).
    kind : {'ecdf', 'hist'}, optional
        Empirical cumulative distribution function (default; a staircase
        per shaper) or histogram (step outlines, density normalised).
    bins : int, optional
        Number of histogram bins (``kind='hist'``), default 50.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (see :func:`impulse_plot`).
    label : str or list of str, optional
        Legend labels, one per shaper; default the result's labels.
    title : str or False, optional
        Figure title; default "Residual energy distribution of <labels>"
        (only when `ax` is not given); False for none.
    legend_loc : str or int or False, optional
        Legend location (matplotlib ``loc``, or 'outside'); default the
        first corner that covers no data, shown for more than one
        shaper.
    rcParams : dict, optional
        Matplotlib rc parameters; default
        ``ct.config.defaults['ctrlplot.rcParams']``.
    **kwargs
        Passed to ``matplotlib.axes.Axes.plot`` (ECDF) or
        ``matplotlib.axes.Axes.hist`` (histogram).

    Returns
    -------
    control.ControlPlot
        ``lines[0, 0]`` lists one artist per shaper (a ``Line2D`` for the
        ECDF, the histogram's patch for ``kind='hist'``).  The x axis is
        the residual energy ``F``, the y axis the cumulative probability
        or the probability density.

    Examples
    --------
    >>> import control_shapers as cs
    >>> plant = cs.UncertainPlant(
    ...     lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {'k': (0.7, 1.3)},
    ...     vectorized=True)
    >>> mc = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), num=256, seed=1)
    >>> cplt = cs.monte_carlo_plot(mc)
    >>> cplt.axes[0, 0].get_ylabel()
    'Cumulative probability'
    """
    if not isinstance(result, MonteCarloResult):
        raise TypeError("result must be a MonteCarloResult, got "
                        f"{type(result).__name__}")
    if kind not in ("ecdf", "hist"):
        raise ValueError(f"kind must be 'ecdf' or 'hist', got {kind!r}")
    bins = _validate.count(bins, "bins", minimum=1)
    labels = _labels(label, result.labels)
    rc = _rc(rcParams)
    with plt.rc_context(rc):
        fig, axs, created = _get_axes(ax, (1, 1))
        axes = axs[0, 0]
        lines = _lines_array((1, 1))
        n = result.nsamples
        for costs, name in zip(result.costs, labels):
            if kind == "ecdf":
                x = np.sort(costs)
                y = np.arange(1, n + 1) / n
                line, = axes.plot(x, y, *fmt, drawstyle="steps-post",
                                  label=name, **_cycle(axes, fmt, kwargs),
                                  **kwargs)
                lines[0, 0].append(line)
            else:
                style = {} if _STYLE_KEYS & set(kwargs) else {
                    "linestyle": _LINESTYLES[len(axes.patches)
                                             % len(_LINESTYLES)]}
                _, _, patches = axes.hist(
                    costs, bins=bins, density=True, histtype="step",
                    label=name, **style, **kwargs)
                lines[0, 0].append(patches[0])
        axes.set_xlabel("Residual energy F")
        axes.set_ylabel("Cumulative probability" if kind == "ecdf"
                        else "Probability density")
        axes.grid(True)
        legends = np.full((1, 1), None, dtype=object)
        legends[0, 0] = _legend(axes, legend_loc)
        _set_title(fig, title, "Residual energy distribution of ", labels,
                   f" ({n} samples)", created, ax)
    return ct.ControlPlot(lines, axs, fig, legend=legends)
