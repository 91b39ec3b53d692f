"""Private helpers of the plot modules: axes, labels, legends and titles,
with public python-control and matplotlib API only."""

import textwrap
from os.path import commonprefix

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.legend import Legend

from ..shapers.shaper import Shaper

# Line styles cycled with the colours so that curves stay distinguishable
# in greyscale print; past four curves a sparse marker is added too.
_LINESTYLES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "D", "v", "P")
# Keywords (of Axes.plot) that set a style: then the cycle stays off.
_STYLE_KEYS = {"linestyle", "ls", "dashes", "marker"}
# Candidate legend corners, tried in this order; if every one covers data
# the legend goes outside the axes, to the right.
_CORNERS = ("upper right", "upper left", "lower left", "lower right",
            "center right", "center left", "upper center", "lower center")
_LEGEND_PAD = 4.0               # pixels around a legend kept free of data
# The residual energy F is the square root of an energy: in joules for a
# plant in SI units (kg, N s/m, N/m), as every plant of the docs is.
ENERGY_LABEL = "Residual energy F [\u221aJ]"
# A command normalised to its final value (shaped step) or its bound.
COMMAND_LABEL = "Command u (normalised)"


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
        # Constrained: a close suptitle, room for legends outside the axes.
        fig.set_layout_engine("constrained")
        return fig, np.asarray(axs, dtype=object), True
    axs = _check_ax(ax)
    if axs.size != nrows * ncols:
        raise ValueError(
            f"ax must hold {nrows * ncols} axes (shape {shape}), got "
            f"{axs.size}")
    return axs.flat[0].figure, axs.reshape(shape), False


def _check_ax(ax):
    """`ax` (one Axes or an array of them) as an object array, else raise."""
    axs = np.atleast_1d(np.asarray(ax, dtype=object))
    if axs.size == 0 or not all(isinstance(a, Axes) for a in axs.flat):
        raise TypeError("ax must be a matplotlib.axes.Axes or an array of "
                        f"them, got {ax!r:.60}")
    return axs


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
    if not isinstance(label, (list, tuple, np.ndarray)) or not all(
            isinstance(item, str) for item in label):
        raise TypeError("label must be a str or a list of str (one per "
                        f"trace), got {label!r:.60}")
    label = list(label)
    if len(label) != len(defaults):
        raise ValueError(f"label must give {len(defaults)} label(s), got "
                         f"{len(label)}")
    return label


def _cycle(ax, fmt, kwargs):
    """Style keywords for the next curve of `ax`: a line style (and past
    four curves a sparse marker) cycled with the colours, unless `fmt` or
    `kwargs` set a style."""
    if fmt or _STYLE_KEYS & set(kwargs):
        return {}
    index = sum(1 for line in ax.get_lines()
                if not line.get_label().startswith("_")
                and line.get_gid() != "vtol")
    return _style(index)


def _style(index):
    """The style keywords of the `index`-th curve (from 0): the one rule
    of the package's figures (``line_style``, ``_cycle``)."""
    style = {"linestyle": _LINESTYLES[index % len(_LINESTYLES)]}
    if index >= len(_LINESTYLES):
        style.update(marker=_MARKERS[(index // len(_LINESTYLES) - 1)
                                     % len(_MARKERS)],
                     markevery=0.1, markersize=4)
    return style


# An impulse plot's markers: a shape per shaper, and a fill per round of
# the shapes (full, open, then half-filled), so that 24 shapers differ in
# grey without the stems' line style (coincident dashed stems look
# broken).
_FILLSTYLES = ("full", "none", "top", "right")


def _impulse_marker(index):
    """Marker keywords of the `index`-th shaper (from 0) of an impulse
    plot."""
    return {"marker": _MARKERS[index % len(_MARKERS)],
            "fillstyle": _FILLSTYLES[(index // len(_MARKERS))
                                     % len(_FILLSTYLES)]}


def _as_drawn(line):
    """Display coordinates (n, 2) of a line as drawn (steps expanded)."""
    x = np.asarray(line.get_xdata(orig=False), dtype=float).ravel()
    y = np.asarray(line.get_ydata(orig=False), dtype=float).ravel()
    style = line.get_drawstyle()
    if style.startswith("steps") and x.size > 1:
        xs, ys = np.repeat(x, 2)[1:], np.repeat(y, 2)[:-1]
        if style in ("steps", "steps-pre"):
            xs, ys = np.repeat(x, 2)[:-1], np.repeat(y, 2)[1:]
        x, y = xs, ys
    return line.get_transform().transform(np.column_stack([x, y]))


def _densify(xy, step=2.0):
    """Points every `step` pixels along the segments of a polyline (NaN
    breaks it), so that a long straight segment counts as data too."""
    p0, p1 = xy[:-1], xy[1:]
    keep = np.all(np.isfinite(p0), axis=1) & np.all(np.isfinite(p1), axis=1)
    p0, p1 = p0[keep], p1[keep]
    finite = xy[np.all(np.isfinite(xy), axis=1)]
    if p0.size == 0:
        return finite
    n = np.clip(np.ceil(np.hypot(*(p1 - p0).T) / step), 1, 5000).astype(int)
    index = np.repeat(np.arange(n.size), n)
    frac = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) \
        / np.repeat(n, n)
    return np.vstack([p0[index] + frac[:, None] * (p1 - p0)[index], finite])


def _data_points(ax):
    """Display coordinates of everything drawn in `ax` (lines, patches)."""
    parts = [_densify(_as_drawn(line)) for line in ax.get_lines()
             if line.get_visible()]
    for patch in ax.patches:
        verts = patch.get_transform().transform(
            patch.get_path().vertices)
        parts.append(_densify(verts))
    return np.vstack(parts) if parts else np.empty((0, 2))


def _place_legend(ax, handles, names):
    """A legend in the corner of `ax` that covers no data and no text of
    the axes (the first such of _CORNERS), else outside the axes on the
    right."""
    fig = ax.figure
    get_renderer = getattr(fig.canvas, "get_renderer", None)
    if get_renderer is None:                # a backend without one
        return ax.legend(handles, names, loc="best")
    renderer = get_renderer()
    ax.autoscale_view()
    points = _data_points(ax)
    # Annotations (a band's name, a tolerance's value) stay readable too.
    texts = [text.get_window_extent(renderer) for text in ax.texts
             if text.get_visible() and text.get_text()]
    for loc in _CORNERS:
        legend = ax.legend(handles, names, loc=loc)
        box = legend.get_window_extent(renderer).padded(_LEGEND_PAD)
        inside = ((points[:, 0] >= box.x0) & (points[:, 0] <= box.x1)
                  & (points[:, 1] >= box.y0) & (points[:, 1] <= box.y1))
        if not inside.any() and not any(box.overlaps(t) for t in texts):
            return legend
    return _outside_legend(ax, handles, names, renderer)


def _outside_legend(ax, handles, names, renderer=None, *, under=True,
                    **style):
    """A legend outside `ax`: on the right if it is narrow (at most a
    third of the axes' width) or not `under`, else (bottom-row axes)
    under the x label, in as many columns as fit.  `style`: more
    ``Axes.legend`` keywords."""
    legend = ax.legend(handles, names, loc="upper left",
                       bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                       **style)
    if not under:
        return legend
    if renderer is None:
        get_renderer = getattr(ax.figure.canvas, "get_renderer", None)
        if get_renderer is None:
            return legend
        renderer = get_renderer()
    spec = ax.get_subplotspec()
    if legend.get_window_extent(renderer).width <= ax.bbox.width / 3 or (
            spec is not None and not spec.is_last_row()):
        return legend
    legend.remove()
    # Below the tick labels and the x label (in axes fractions).
    below = ax.get_tightbbox(renderer)
    y = (below.y0 - ax.bbox.y0) / ax.bbox.height - 0.02
    for ncol in range(len(handles), 0, -1):
        legend = ax.legend(handles, names, loc="upper center", ncol=ncol,
                           bbox_to_anchor=(0.5, y), borderaxespad=0.0,
                           **style)
        if ncol == 1 or legend.get_window_extent(renderer).width \
                <= ax.bbox.width:
            return legend
    return legend


def _check_legend_loc(legend_loc):
    """`legend_loc` if it is one the plots take (None, False, 'auto',
    'outside' or a matplotlib ``loc``: a name, a code 0-10 or an (x, y)
    pair in axes fractions), else raise naming it."""
    if legend_loc is None or legend_loc is False:
        return legend_loc
    if isinstance(legend_loc, str):
        if legend_loc in ("auto", "outside") or legend_loc in Legend.codes:
            return legend_loc
        raise ValueError(
            "legend_loc must be None, False, 'auto', 'outside' or a "
            f"matplotlib location ({', '.join(map(repr, Legend.codes))}), "
            f"got {legend_loc!r:.60}")
    if isinstance(legend_loc, (bool, np.bool_)):
        raise TypeError("legend_loc must be None, False, a str, an int or "
                        "an (x, y) pair, got True")
    if isinstance(legend_loc, (int, np.integer)):
        if 0 <= legend_loc <= 10:
            return int(legend_loc)
        raise ValueError("legend_loc as a matplotlib code must be in "
                         f"0..10, got {legend_loc}")
    if isinstance(legend_loc, tuple) and len(legend_loc) == 2 and all(
            isinstance(v, (int, float, np.integer, np.floating))
            and not isinstance(v, (bool, np.bool_)) for v in legend_loc):
        if all(np.isfinite(float(v)) for v in legend_loc):
            return legend_loc
        raise ValueError("legend_loc as an (x, y) pair must be finite, got "
                         f"{legend_loc!r:.60}")
    raise TypeError("legend_loc must be None, False, a str, an int or an "
                    f"(x, y) pair, got {type(legend_loc).__name__}")


def _legend(ax, legend_loc, *, under=True, **style):
    """Legend of the labelled lines and patches of `ax` (shown if more
    than one, or if `legend_loc` is given; never if it is False).

    By default (None or 'auto') it goes to the first corner that covers
    no data, else outside the axes on the right ('outside', moved under
    the axes if wide and `under`); any other `legend_loc` is
    matplotlib's ``loc``.  `style`: more ``Axes.legend`` keywords for an
    'outside' or a matplotlib location.
    """
    if legend_loc is False:
        return None
    handles, names = [], []
    for artist in list(ax.get_lines()) + list(ax.patches):
        name = artist.get_label()
        if name.startswith("_") or name in names:
            continue
        handles.append(artist)
        names.append(name)
    if not handles or (legend_loc is None and len(handles) < 2):
        return None
    if legend_loc is None or legend_loc == "auto":
        return _place_legend(ax, handles, names)
    if legend_loc == "outside":
        return _outside_legend(ax, handles, names, under=under, **style)
    return ax.legend(handles, names, loc=legend_loc, **style)


def _set_title(fig, title, prefix, names, suffix, created, ax):
    """Set the suptitle: `title` if a string; the default ``prefix + names +
    suffix`` (merged with an existing default title of the same kind) when
    no `ax` was given; nothing for ``title=False``."""
    if title is False:
        return
    if title is not None:
        _fit_suptitle(fig, str(title))
        return
    if ax is not None:
        return
    old = _suptitle_text(fig)
    if not created and old.startswith(prefix) and old.endswith(suffix):
        middle = old[len(prefix):len(old) - len(suffix)] if suffix else \
            old[len(prefix):]
        merged = [n for n in middle.split(", ") if n]
        names = merged + [n for n in names if n not in merged]
    _fit_suptitle(fig, prefix + ", ".join(names) + suffix)


def _fit_suptitle(fig, text):
    """Set the suptitle, wrapped onto lines that fit the figure's width."""
    title = fig.suptitle(text)
    get_renderer = getattr(fig.canvas, "get_renderer", None)
    if get_renderer is None:
        return title
    width = title.get_window_extent(get_renderer()).width
    available = 0.95 * fig.bbox.width
    if width > available:
        chars = max(20, int(len(text) * available / width))
        title.set_text("\n".join(textwrap.wrap(text, chars)))
    return title


def _suptitle_text(fig):
    """Text of the figure's suptitle ('' if none)."""
    # Unwrapped: _fit_suptitle breaks long titles at spaces.
    getter = getattr(fig, "get_suptitle", None)     # matplotlib >= 3.8
    if getter is not None:
        return getter().replace("\n", " ")
    text = getattr(fig, "_suptitle", None)
    return text.get_text().replace("\n", " ") if text is not None else ""


def _include_zero(axes):
    """Make the y-limits of `axes` include 0, as autoscaling goes on.

    A command starts from rest: without 0 on the axis its first step
    looks as if it started from the bottom of the axes.
    """
    x0 = axes.dataLim.x0 if np.isfinite(axes.dataLim.x0) else 0.0
    axes.update_datalim([(x0, 0.0)], updatex=False)
    axes.autoscale_view()


def _lines_array(shape):
    lines = np.empty(shape, dtype=object)
    for index in np.ndindex(shape):
        lines[index] = []
    return lines


# -- argument helpers of the plot functions ----------------------------------
def _merge_titles(titles):
    """python-control's rule: common prefix up to a space, then the
    distinct remainders joined by commas."""
    titles = [t for t in titles if t]
    if not titles:
        return None
    merged = titles[0]
    for title in titles[1:]:
        common = commonprefix([merged, title])
        cut = common.rfind(" ")
        common = common[:cut] if cut > 0 else ""
        rest = title[len(common):]
        if rest and not merged.endswith(rest):
            merged += ("," if common else ";") + rest
    return merged


def _response_names(responses):
    """Default legend label of each response: its shaper's name(s), else
    its ``sysname``."""
    names = []
    for k, resp in enumerate(responses):
        shaper = getattr(resp, "shaper", None)
        shapers = shaper if isinstance(shaper, (list, tuple)) else [shaper]
        named = [s.name for s in shapers if isinstance(s, Shaper) and s.name]
        if named and len(named) == len(shapers):
            names.append(" / ".join(dict.fromkeys(named)))
        else:
            names.append(resp.sysname or f"response[{k}]")
    return names


def _response_axes(ax, plot_inputs):
    """(figure, axes array, created, plot_inputs) of shaped_response_plot."""
    if ax is not None:
        axs = _check_ax(ax)
        if axs.size == 1:
            if plot_inputs:
                raise ValueError("plot_inputs=True needs two axes (output "
                                 "and command); ax is one Axes")
            return axs.flat[0].figure, axs.reshape(1, 1), False, False
        fig, axs, created = _get_axes(axs, (2, 1))
        return fig, axs, created, True
    shape = (2, 1) if plot_inputs is not False else (1, 1)
    fig, axs, created = _get_axes(None, shape, sharex=True)
    return fig, axs, created, shape == (2, 1)


def _param_labels(param_labels, names):
    """Axis label of each parameter from `param_labels` (dict, sequence or
    None)."""
    if param_labels is None:
        return list(names)
    if isinstance(param_labels, dict):
        unknown = set(param_labels) - set(names)
        if unknown:
            raise ValueError(f"param_labels names unknown parameters "
                             f"{sorted(unknown)}; the parameters are "
                             f"{list(names)}")
        labels = [param_labels.get(n, n) for n in names]
    elif isinstance(param_labels, (list, tuple)):
        if len(param_labels) != len(names):
            raise ValueError(f"param_labels must give {len(names)} "
                             f"label(s), got {len(param_labels)}")
        labels = list(param_labels)
    else:
        raise TypeError("param_labels must be a dict {name: label} or a "
                        f"list of str, got {type(param_labels).__name__}")
    if not all(isinstance(label, str) for label in labels):
        raise TypeError("param_labels must hold str labels")
    return labels
