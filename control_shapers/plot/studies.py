"""Plots of studies: the residual-energy distributions of a Monte Carlo
analysis (:func:`~control_shapers.monte_carlo`)."""

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from .. import _validate
from ..validation.analysis import MonteCarloResult
from ._axes import (
    ENERGY_LABEL,
    _check_legend_loc,
    _cycle,
    _get_axes,
    _labels,
    _legend,
    _lines_array,
    _rc,
    _set_title,
)

__all__ = ["monte_carlo_plot"]


def monte_carlo_plot(result, *fmt, kind="ecdf", bins=50, ax=None, label=None,
                     title=None, legend_loc=None, rcParams=None, **kwargs):
    """Plot the residual-energy distributions of a Monte Carlo analysis.

    Parameters
    ----------
    result : MonteCarloResult
        The result of :func:`~control_shapers.monte_carlo`.
    *fmt : str, optional
        Matplotlib format string for the lines (ECDF staircases or
        histogram outlines).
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
        Passed to ``matplotlib.axes.Axes.plot`` (for both kinds: a
        histogram is drawn as the step outline of ``numpy.histogram``).

    Returns
    -------
    control.ControlPlot
        ``lines[0, 0]`` lists one ``Line2D`` per shaper (the ECDF's
        staircase, or the histogram's outline for ``kind='hist'``).  The x axis is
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
    _check_legend_loc(legend_loc)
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
                # The outline as a line, so that it takes the one rule's
                # markers too (a patch takes none): from 0 up the first
                # edge, across each bin, down to 0 at the last edge.
                density, edges = np.histogram(costs, bins=bins,
                                              density=True)
                x = np.concatenate([edges[:1], edges])
                y = np.concatenate([[0.0], density, [0.0]])
                line, = axes.plot(x, y, *fmt, drawstyle="steps-post",
                                  label=name, **_cycle(axes, fmt, kwargs),
                                  **kwargs)
                lines[0, 0].append(line)
        axes.set_xlabel(ENERGY_LABEL)
        axes.set_ylabel("Cumulative probability" if kind == "ecdf"
                        else "Probability density")
        axes.grid(True)
        legends = np.full((1, 1), None, dtype=object)
        legends[0, 0] = _legend(axes, legend_loc)
        _set_title(fig, title, "Residual energy distribution of ", labels,
                   f" ({n} samples)", created, ax)
    return ct.ControlPlot(lines, axs, fig, legend=legends)
