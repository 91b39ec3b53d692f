"""control_shapers: input shapers and minimax robust command shaping.

An extension of python-control (``import control as ct``) following T.
Singh, "Minimax Design of Robust Controllers for Flexible Systems":

* **Shapers** (:mod:`~control_shapers.shaper`): :class:`Shaper`, the impulse
  sequence (time-delay filter) ``sum_i A_i exp(-s T_i)``, its frequency
  response, FIR transfer function, digitization and residual vibration.
* **Shaper families** (:mod:`~control_shapers.families`): ZV, ZVD, ZVDD,
  ZVDDD, ZVDn, MZV, Singh-Vadali :class:`TimeDelayFilter` (Eqs. 1-5), the EI
  family, unity-magnitude UMZV/UMZVD, specified insensitivity :class:`SI`,
  multi-mode filters (Eqs. 6-7), and :func:`from_plant` /
  :func:`from_poles`, which design one for the modes of a plant.
* **Plants** (:mod:`~control_shapers.plant`): :class:`MechanicalSystem`
  (``M y'' + C y' + K y = D u`` with its energy) and :class:`UncertainPlant`
  (a box of uncertain parameters, optionally :class:`Gaussian`-weighted).
* **Residual engine** (:mod:`~control_shapers.engine`,
  :mod:`~control_shapers.residual`, :mod:`~control_shapers.response`): the
  closed-form (Van Loan) terminal state and residual energy of Sec. V with
  analytic gradients, batched over parameter samples
  (:class:`ResidualEngine`; :class:`IntegrationEngine` integrates instead),
  and :func:`residual_response` over the uncertain box.
* **Minimax design** (:mod:`~control_shapers.minimax`): robust time-delay
  filters minimizing the worst-case residual energy (Sec. VI.A,
  :func:`minimax_design`, :func:`worst_case`, :func:`worst_residual`).
* **Tolerance design** (:mod:`~control_shapers.tolerance`): the shortest
  positive filter whose residual vibration stays within a tolerance on
  every mode over the uncertain box (:func:`tolerance_design`, also
  ``SI.from_plant``, and :func:`shortest_filter` on mode points).
* **Bang-bang design** (:mod:`~control_shapers.profile`,
  :mod:`~control_shapers.bangbang`): the :class:`BangBang` profile and
  time-optimal, robust time-optimal and minimax switch times (Sec. VI.B,
  :func:`bangbang_design`).
* **Simulation** (:mod:`~control_shapers.simulate`): exact validation with
  ``ct.forced_response`` (:func:`shaped_response`,
  :func:`bangbang_response`, :func:`measured_residual_vibration`).
* **Plots** (:mod:`~control_shapers.plot`): ``*_plot`` functions returning
  ``ct.ControlPlot`` objects.
* **Analysis and Monte Carlo** (:mod:`~control_shapers.analysis`):
  :func:`monte_carlo` residual statistics over the parameter distribution,
  :func:`digitize_residuals`.
* **Sweeps** (:mod:`~control_shapers.sweep`): :func:`design_sweep` and
  :func:`map_chunks` on any ``concurrent.futures`` executor (Dask too).
* **Deployment** (:mod:`~control_shapers.deploy`): :class:`StreamingShaper`
  (a real-time FIR with a ring buffer) and :meth:`Shaper.to_json` /
  :meth:`Shaper.to_c` for controllers on hardware.
* **Modes from measurements** (:mod:`~control_shapers.identify`):
  :func:`estimate_modes` fits the lightly damped modes of a measured time
  or frequency response (or a power spectrum), with confidence intervals.
* **From estimated modes to a shaper** (:mod:`~control_shapers.from_modes`,
  :mod:`~control_shapers.compare`): the uncertain modal plant and the
  shortest shaper over the modes' intervals, and :func:`compare_shapers`,
  which ranks the classic, SI and minimax candidates.
* **Defaults and warnings** (:mod:`~control_shapers.config`,
  :mod:`~control_shapers.exceptions`).

Frequencies are undamped natural frequencies in rad/s unless a function
says otherwise: the shaper constructors take hertz only through their
``from_hz`` classmethods (``cs.ZV.from_hz(45.0)``), and in plots
``Hz=True`` changes only the axis.  The package's
``__all__`` is the union of its modules' ``__all__`` lists.
"""

__version__ = "0.1.0"

from . import (
    analysis,
    bangbang,
    compare,
    compare_plot,
    config,
    deploy,
    engine,
    exceptions,
    families,
    from_modes,
    identify,
    minimax,
    modal,
    plant,
    plot,
    profile,
    residual,
    response,
    shaper,
    simulate,
    sweep,
    tolerance,
)
from .analysis import *
from .bangbang import *
from .compare import *
from .compare_plot import *
from .config import *
from .deploy import *
from .engine import *
from .exceptions import *
from .families import *
from .from_modes import *
from .identify import *
from .minimax import *
from .modal import *
from .plant import *
from .plot import *
from .plot import residual_plot as residual_plot  # deprecated, not in __all__
from .plot import response_plot as response_plot  # deprecated, not in __all__
from .profile import *
from .residual import *
from .response import *
from .shaper import *
from .simulate import *
from .sweep import *
from .tolerance import *

# One source of truth: each module's __all__ is its public API.
__all__ = [
    *config.__all__, *exceptions.__all__, *shaper.__all__, *families.__all__,
    *plant.__all__, *modal.__all__, *engine.__all__, *residual.__all__,
    *response.__all__, *minimax.__all__, *profile.__all__, *bangbang.__all__,
    *simulate.__all__, *plot.__all__, *analysis.__all__, *sweep.__all__,
    *deploy.__all__, *identify.__all__, *from_modes.__all__, *compare.__all__,
    *compare_plot.__all__, *tolerance.__all__,
]
