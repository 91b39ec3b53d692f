r"""control_shapers: input shapers and minimax robust command shaping.

An extension of python-control (``import control as ct``) following T.
Singh, "Minimax Design of Robust Controllers for Flexible Systems".  The
package is layered; each subpackage imports only those listed before it:

* :mod:`~control_shapers.shapers`: the value types, :class:`Shaper` (the
  impulse sequence :math:`\sum_i A_i e^{-s T_i}`, with its frequency response,
  FIR transfer function, digitization, residual vibration, JSON and C
  export) and the bang-bang command :class:`BangBang`.
* :mod:`~control_shapers.plants`: :class:`MechanicalSystem`
  (:math:`M \ddot y + C \dot y + K y = D u` with its energy), :class:`UncertainPlant`
  (a box of uncertain parameters, optionally :class:`Gaussian`-weighted),
  the uncertain modal plant of estimated modes
  (:func:`uncertain_plant_from_modes`) and the modes of a plant that ring
  (:func:`ringing_modes`).
* :mod:`~control_shapers.families`: ZV, ZVD, ZVDD, ZVDDD, ZVDn, MZV, the
  Singh-Vadali :class:`TimeDelayFilter` (Eqs. 1-5), the EI family,
  UMZV/UMZVD, specified insensitivity :class:`SI`, multi-mode filters
  (Eqs. 6-7) and :func:`from_plant` / :func:`from_poles`.
* :mod:`~control_shapers.residual`: the closed-form (Van Loan and modal)
  terminal state and residual energy of Sec. V with analytic gradients,
  batched over parameter samples (:class:`ResidualEngine`), and
  :func:`residual_response` over the uncertain box.
* :mod:`~control_shapers.validation`: exact validation with
  ``ct.forced_response`` (:func:`shaped_response`), :func:`monte_carlo`
  and :func:`design_sweep` on any ``concurrent.futures`` executor.
* :mod:`~control_shapers.identify`: :func:`estimate_modes`, the lightly
  damped modes of a measured response with confidence intervals.
* :mod:`~control_shapers.design`: :func:`minimax_design` (Sec. VI.A),
  :func:`tolerance_design` (the shortest filter within a vibration
  tolerance over the box), :func:`bangbang_design` (Sec. VI.B),
  :func:`si_from_modes` and :func:`compare_shapers`; every designer
  returns a :class:`DesignResult`.
* :mod:`~control_shapers.plot`: ``*_plot`` functions returning
  ``ct.ControlPlot`` objects.
* :mod:`~control_shapers.deploy`: :class:`StreamingShaper`, a real-time
  FIR filter with a ring buffer.
* :mod:`~control_shapers.config` and :mod:`~control_shapers.exceptions`:
  defaults and warnings.

Frequencies are undamped natural frequencies in rad/s unless a function
says otherwise: the shaper constructors take hertz only through their
``from_hz`` classmethods (``cs.ZV.from_hz(45.0)``), and in plots
``Hz=True`` changes only the axis.  The package's ``__all__`` is the
union of its subpackages' ``__all__`` lists.
"""

__version__ = "0.1.0"

# First of all: python-control imports matplotlib, which refuses an invalid
# MPLBACKEND as it is imported; the command-line job says so in one line.
from . import _backend  # noqa: F401, I001

# The layers, bottom to top (each imports only those before it).
from . import (
    config,
    deploy,
    design,
    exceptions,
    families,
    identify,
    plants,
    plot,
    residual,
    shapers,
    validation,
)
from .config import *
from .deploy import *
from .design import *
from .exceptions import *
from .families import *
from .identify import *
from .plants import *
from .plot import *
from .residual import *
from .shapers import *
from .validation import *

# One source of truth: each subpackage's __all__ is its public API.
__all__ = [
    *config.__all__, *exceptions.__all__, *shapers.__all__, *plants.__all__,
    *families.__all__, *residual.__all__, *validation.__all__,
    *identify.__all__, *design.__all__, *plot.__all__, *deploy.__all__,
]
