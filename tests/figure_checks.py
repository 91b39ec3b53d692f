"""What a reader checks at a glance on any figure, as a function of the
figure after it is drawn: :func:`figure_problems` lists what is wrong.

* a title: the figure's suptitle, or a title on every axes;
* axis labels: a y label on every axes and an x label on the bottom axes
  of every column; a label with a unit in brackets (``"Time [s]"``)
  unless the quantity has none the package could know
  (:data:`UNITLESS`);
* no legend over data: no point of a visible line of the figure (sampled
  every 2 pixels along its segments, steps expanded) and no marker lies
  inside a legend's bounding box, in display coordinates after
  ``fig.canvas.draw()`` (constrained layout included);
* lines distinguishable in grey: within one axes, any two labelled lines
  (the visible lines with a label, and the entries of its legends) differ
  in line style (dash pattern), marker (shape and fill: full, open or
  half-filled) or grey level (relative luminance
  of the colour, sRGB linearised and weighted as Rec. 709, at least
  :data:`MIN_LUMINANCE_STEP` apart).  Filled patches and images are
  exempt unless they carry a legend entry; then they differ from each
  other in hatch or grey level, and always from a line.

The checks are independent of the package's own legend placement.
"""

import re

import numpy as np
from matplotlib.collections import PathCollection
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

# Labels of quantities with no unit the package could know: amplitudes
# normalised to the command, probabilities, counts, the bare names of
# uncertain parameters (short identifiers such as ``k``) and the named
# signals of a user's plant (a package default "Output theta_l", or
# "Output" for a plant whose signals have no names; the
# examples give units).
UNITLESS = re.compile(
    r"(?i:amplitude|magnitude|probability|fraction|count|ecdf|samples|normali[sz]ed|"
    r"ratio)|^[a-z_][a-z0-9_]{0,5}$|\[-\]|^Output( \S+)?$|"
    r"^Shaped command( \S+)?$")
_UNIT = re.compile(r"\[(?!\d+\])[^\]]+\]")      # "y[0]" is no unit
_PAD = 1.0      # pixels: a point on the legend's frame edge is not "under"
# Two grey levels a reader tells apart on a greyscale print.
MIN_LUMINANCE_STEP = 0.25
_NO_MARKER = ("None", "none", "", " ", None)


def _drawn_xy(line):
    x = np.asarray(line.get_xdata(orig=False), dtype=float).ravel()
    y = np.asarray(line.get_ydata(orig=False), dtype=float).ravel()
    style = line.get_drawstyle()
    if style.startswith("steps") and x.size > 1:
        if style == "steps-post":
            x, y = np.repeat(x, 2)[1:], np.repeat(y, 2)[:-1]
        elif style == "steps-mid":
            mid = (x[:-1] + x[1:]) / 2
            x = np.concatenate([[x[0]], np.repeat(mid, 2), [x[-1]]])
            y = np.repeat(y, 2)
        else:
            x, y = np.repeat(x, 2)[:-1], np.repeat(y, 2)[1:]
    return line.get_transform().transform(np.column_stack([x, y]))


def _sample(xy, step=2.0):
    out = [xy[np.all(np.isfinite(xy), axis=1)]]
    for p0, p1 in zip(xy[:-1], xy[1:]):
        if not (np.all(np.isfinite(p0)) and np.all(np.isfinite(p1))):
            continue
        n = int(min(5000, max(1, np.ceil(np.hypot(*(p1 - p0)) / step))))
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        out.append(p0 + t * (p1 - p0))
    return np.vstack(out)


def data_points(ax):
    """Display coordinates of the data drawn in `ax`: its visible lines
    (line segments sampled, or markers only) and scatter points, clipped
    to the axes' box (what is clipped is not drawn)."""
    parts = []
    for line in ax.get_lines():
        if not line.get_visible() or line.get_gid() == "reference":
            continue
        xy = _drawn_xy(line)
        if line.get_linestyle() in ("None", "none", " ", ""):
            parts.append(xy[np.all(np.isfinite(xy), axis=1)])
        else:
            parts.append(_sample(xy))
    for coll in ax.collections:
        if isinstance(coll, PathCollection) and coll.get_visible():
            parts.append(coll.get_offset_transform().transform(
                coll.get_offsets()))
    if not parts:
        return np.empty((0, 2))
    pts = np.vstack(parts)
    box = ax.bbox
    keep = ((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1)
            & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1))
    return pts[keep]


def _plot_axes(fig):
    """The axes that show data (colour bars excluded)."""
    return [ax for ax in fig.get_axes() if ax.get_visible()
            and ax.get_label() != "<colorbar>" and ax.axison]


def _suptitle(fig):
    # python-control hides a figure's texts when it draws into it again,
    # its own title included: a hidden title is no title.
    text = getattr(fig, "_suptitle", None)
    return text.get_text() if text is not None and text.get_visible() \
        else ""


def _axes_title(ax):
    # The same for an axes title: ``ax.get_title()`` reads a hidden one.
    titles = (ax.title, getattr(ax, "_left_title", None),
              getattr(ax, "_right_title", None))
    return " ".join(t.get_text() for t in titles
                    if t is not None and t.get_visible()).strip()


def _label_problems(ax, which, label):
    if not label.strip():
        return [f"axes {ax.get_title() or id(ax)!r}: no {which} label"]
    if not _UNIT.search(label) and not UNITLESS.search(label):
        return [f"{which} label {label!r} has no unit in brackets"]
    return []


def luminance(color):
    """Relative luminance (0 black, 1 white) of a matplotlib colour: the
    sRGB components linearised, weighted 0.2126, 0.7152, 0.0722 (Rec. 709)."""
    rgb = np.asarray(to_rgb(color), dtype=float)
    linear = np.where(rgb <= 0.04045, rgb / 12.92,
                      ((rgb + 0.055) / 1.055) ** 2.4)
    return float(linear @ np.array([0.2126, 0.7152, 0.0722]))


def _dashes(artist):
    """The dash pattern of a line or patch edge ("none" if undrawn)."""
    ls = artist.get_linestyle()
    if ls in _NO_MARKER:
        return "none"
    # The pattern drawn (a legend's patch copies it, not the name).
    _, dashes = getattr(artist, "_unscaled_dash_pattern", (0, ls))
    if dashes is None:
        return "solid"
    return dashes if isinstance(dashes, str) else tuple(dashes)


def _grey_key(artist):
    """(kind, style, marker, luminance) of a line or a legend patch, what
    is left of it on a greyscale print; None for other artists.  An
    unfilled patch (a step histogram) is its edge, a line."""
    if isinstance(artist, Patch) and not artist.get_fill():
        return "line", _dashes(artist), "none", \
            luminance(artist.get_edgecolor())
    if isinstance(artist, Line2D):
        style = _dashes(artist)
        marker = artist.get_marker()
        marker = "none" if marker in _NO_MARKER else str(marker)
        fill = artist.get_fillstyle()
        if marker != "none" and fill != "full":
            marker += f" ({fill})"     # an open or half-filled marker
        face = artist.get_markerfacecolor()
        color = artist.get_color() if style != "none" else (
            artist.get_markeredgecolor() if fill == "none"
            or str(face).lower() == "none" else face)
        if marker == "none" and style == "none":
            return None                       # draws nothing
        return "line", style, marker, luminance(color)
    if isinstance(artist, Patch):
        return "patch", artist.get_hatch() or "", "", \
            luminance(artist.get_facecolor())
    return None


def _alike_in_grey(first, second):
    return first[:3] == second[:3] and \
        abs(first[3] - second[3]) < MIN_LUMINANCE_STEP


def _labelled(ax):
    """{label: grey key} of the labelled visible lines of `ax`."""
    keys = {}
    for line in ax.get_lines():
        name = line.get_label()
        if line.get_visible() and not name.startswith("_") \
                and name not in keys:
            key = _grey_key(line)
            if key is not None:
                keys[name] = key
    for patch in ax.patches:            # labelled: a legend entry
        name = patch.get_label()
        if patch.get_visible() and not name.startswith("_") \
                and name not in keys:
            keys[name] = _grey_key(patch)
    return keys


def _legend_entries(legend):
    handles = getattr(legend, "legend_handles", None)
    if handles is None:                       # matplotlib < 3.7
        handles = legend.legendHandles
    keys = {}
    for handle, text in zip(handles, legend.get_texts()):
        key = _grey_key(handle) if handle is not None else None
        if key is not None and text.get_text() not in keys:
            keys[text.get_text()] = key
    return keys


def grey_problems(fig):
    """Pairs of labelled lines (or legend entries) of one axes of `fig`
    that look the same in greyscale (a list of str, empty if none)."""
    groups = []
    for ax in _plot_axes(fig):
        groups.append((ax, _labelled(ax)))
        if ax.get_legend() is not None:
            groups.append((ax, _legend_entries(ax.get_legend())))
    groups += [(None, _legend_entries(legend)) for legend in fig.legends]
    problems = []
    for ax, keys in groups:
        names = list(keys)
        for i, first in enumerate(names):
            for second in names[i + 1:]:
                if _alike_in_grey(keys[first], keys[second]):
                    where = "a figure legend" if ax is None else \
                        f"the axes {ax.get_ylabel()!r}"
                    problems.append(
                        f"{first!r} and {second!r} look alike in grey in "
                        f"{where} (same style and marker, luminance "
                        f"{keys[first][3]:.2f} and {keys[second][3]:.2f})")
    return list(dict.fromkeys(problems))


def figure_problems(fig):
    """The problems of `fig` (a list of str, empty if none)."""
    fig.canvas.draw()
    axes = _plot_axes(fig)
    problems = []
    if not _suptitle(fig).strip() and not all(
            _axes_title(ax) for ax in axes):
        problems.append("no title (neither a suptitle nor one per axes)")
    renderer = fig.canvas.get_renderer()
    points = [data_points(ax) for ax in axes]
    for ax in axes:
        problems += _label_problems(ax, "y", ax.get_ylabel())
        spec = ax.get_subplotspec()
        bottom = spec is None or spec.is_last_row() or not any(
            other is not ax and other.get_subplotspec() is not None
            and other.get_subplotspec().colspan == spec.colspan
            and other.get_subplotspec().rowspan.start > spec.rowspan.start
            for other in axes)
        if bottom:
            problems += _label_problems(ax, "x", ax.get_xlabel())
    legends = [ax.get_legend() for ax in axes] + list(fig.legends)
    for legend in legends:
        if legend is None or not legend.get_visible():
            continue
        box = legend.get_window_extent(renderer)
        for ax, pts in zip(axes, points):
            under = ((pts[:, 0] > box.x0 + _PAD) & (pts[:, 0] < box.x1 - _PAD)
                     & (pts[:, 1] > box.y0 + _PAD)
                     & (pts[:, 1] < box.y1 - _PAD))
            if under.any():
                problems.append(
                    f"legend {[t.get_text() for t in legend.get_texts()]} "
                    f"covers {int(under.sum())} data points of the axes "
                    f"{ax.get_ylabel()!r}")
    return problems + grey_problems(fig)
