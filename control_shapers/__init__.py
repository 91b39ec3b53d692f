"""control_shapers: input shapers and minimax robust command shaping.

An extension of python-control (``import control as ct``) with

* :class:`Shaper`, the impulse sequence (time-delay filter)
  ``sum_i A_i exp(-s T_i)``, and the classic shaper families (ZV, ZVD,
  ZVDD, MZV, the EI family, Singh-Vadali time-delay filters),
* validation of shaped commands with ``ct.forced_response``,
* plotting helpers that return ``ct.ControlPlot`` objects.

Frequencies are undamped natural frequencies in rad/s unless a function
says otherwise (``Hz=True`` selects hertz where offered).
"""

__version__ = "0.1.0"

from .config import reset_defaults
from .exceptions import ShaperWarning, RoundingWarning, ConvergenceWarning
from .shaper import Shaper
