"""Every ``*_plot`` function: each draws a data object and returns a
``ct.ControlPlot``.

Drawing only: the numbers come from the computation layers
(:func:`~control_shapers.residual_vibration_response`,
:func:`~control_shapers.profile_response`,
:func:`~control_shapers.shaped_response`,
:func:`~control_shapers.residual_response`,
:func:`~control_shapers.monte_carlo`, :func:`~control_shapers.compare_shapers`),
whose results draw themselves with ``.plot()``.  The functions follow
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

Frequencies are always in rad/s; ``Hz=True`` only changes the axis
(values divided by 2 pi, label in Hz), as in python-control.  Curves cycle
line styles with the colours (and add sparse markers past four curves),
unless a format string or a style keyword is given, so that they stay
distinguishable in greyscale; :func:`~control_shapers.line_style` gives
the same styles to a user's own curves.  The default legend (``legend_loc=None``)
goes to the first corner of the axes that covers no drawn data, else
outside the axes on the right (``legend_loc='outside'``).
"""

from . import compare, responses, shapers, studies, styles
from .compare import *
from .responses import *
from .shapers import *
from .studies import *
from .styles import *

__all__ = [
    *shapers.__all__,
    *responses.__all__,
    *studies.__all__,
    *compare.__all__,
    *styles.__all__,
]
