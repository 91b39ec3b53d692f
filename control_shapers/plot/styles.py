"""The line styles of the package's figures, for a user's own curves."""

from .. import _validate
from ._axes import _style

__all__ = ["line_style"]


def line_style(index):
    """Style keywords of the `index`-th curve of a figure, as the package's
    plots draw it.

    The curves of one axes cycle the line styles solid, dashed, dash-dot
    and dotted, with the colours of matplotlib's cycle; from the fifth
    curve on a sparse marker is added.  Curves drawn with these keywords
    stay distinguishable in greyscale print.

    Parameters
    ----------
    index : int
        Position of the curve among the curves of its axes, from 0.

    Returns
    -------
    dict
        Keywords of ``matplotlib.axes.Axes.plot``: ``linestyle``, and from
        ``index = 4`` on also ``marker``, ``markevery`` and ``markersize``.

    Raises
    ------
    TypeError
        If `index` is not an integer.
    ValueError
        If `index` is negative.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> import control_shapers as cs
    >>> cs.line_style(0), cs.line_style(1)
    ({'linestyle': '-'}, {'linestyle': '--'})
    >>> sorted(cs.line_style(4))
    ['linestyle', 'marker', 'markersize', 'markevery']
    >>> t = np.linspace(0.0, 1.0, 50)
    >>> fig, ax = plt.subplots()
    >>> for k in range(3):
    ...     _ = ax.plot(t, t**k, label=f"t^{k}", **cs.line_style(k))
    >>> [line.get_linestyle() for line in ax.get_lines()]
    ['-', '--', '-.']
    >>> plt.close(fig)
    """
    return _style(_validate.count(index, "index", minimum=0))
