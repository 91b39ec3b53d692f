"""Private helpers of :mod:`control_shapers.plot`: axes, labels, legends and
titles, with public python-control and matplotlib API only."""

import control as ct
import matplotlib.pyplot as plt
import numpy as np


def _rc(rcParams):
    return ct.config.defaults["ctrlplot.rcParams"] if rcParams is None \
        else rcParams


def _get_axes(ax, shape, sharex=False):
    """(figure, 2-D array of axes, created) for the `ax` keyword."""
    nrows, ncols = shape
    if ax is None:
        fig = plt.gcf()
        existing = fig.get_axes()
        if len(existing) == nrows * ncols:
            return fig, np.asarray(existing, dtype=object).reshape(shape), False
        if existing:
            fig = plt.figure()
        axs = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False)
        fig.set_layout_engine("tight")
        return fig, np.asarray(axs, dtype=object), True
    axs = np.atleast_1d(np.asarray(ax, dtype=object))
    if axs.size != nrows * ncols:
        raise ValueError(
            f"ax must hold {nrows * ncols} axes (shape {shape}), got "
            f"{axs.size}")
    return axs.flat[0].figure, axs.reshape(shape), False


def _as_list(objects, cls, argname):
    items = list(objects) if isinstance(objects, (list, tuple)) else [objects]
    if not items:
        raise ValueError(f"{argname} must not be empty")
    for item in items:
        if not isinstance(item, cls):
            raise TypeError(f"{argname} must be a {cls.__name__} or a list "
                            f"of them, got {type(item).__name__}")
    return items


def _labels(label, defaults):
    """One legend label per trace from `label` (None, str or list)."""
    if label is None:
        return list(defaults)
    if isinstance(label, str):
        label = [label]
    label = list(label)
    if len(label) != len(defaults):
        raise ValueError(f"label must give {len(defaults)} label(s), got "
                         f"{len(label)}")
    return [str(item) for item in label]


def _legend(ax, legend_loc, default_loc):
    """Legend of the labelled lines of `ax` (shown if more than one, or if
    `legend_loc` is given; never if it is False)."""
    if legend_loc is False:
        return None
    handles, names = [], []
    for line in ax.get_lines():
        name = line.get_label()
        if name.startswith("_") or name in names:
            continue
        handles.append(line)
        names.append(name)
    if not handles or (legend_loc is None and len(handles) < 2):
        return None
    return ax.legend(handles, names,
                     loc=default_loc if legend_loc is None else legend_loc)


def _set_title(fig, title, prefix, names, suffix, created, ax):
    """Set the suptitle: `title` if a string; the default ``prefix + names +
    suffix`` (merged with an existing default title of the same kind) when
    no `ax` was given; nothing for ``title=False``."""
    if title is False:
        return
    if title is not None:
        fig.suptitle(str(title))
        return
    if ax is not None:
        return
    old = _suptitle_text(fig)
    if not created and old.startswith(prefix) and old.endswith(suffix):
        middle = old[len(prefix):len(old) - len(suffix)] if suffix else \
            old[len(prefix):]
        merged = [n for n in middle.split(", ") if n]
        names = merged + [n for n in names if n not in merged]
    fig.suptitle(prefix + ", ".join(names) + suffix)


def _suptitle_text(fig):
    """Text of the figure's suptitle ('' if none)."""
    getter = getattr(fig, "get_suptitle", None)     # matplotlib >= 3.8
    if getter is not None:
        return getter()
    text = getattr(fig, "_suptitle", None)
    return text.get_text() if text is not None else ""


def _lines_array(shape):
    lines = np.empty(shape, dtype=object)
    for index in np.ndindex(shape):
        lines[index] = []
    return lines
