"""control_shapers: input shapers and minimax robust command shaping.

An extension of python-control (``import control as ct``) with

* :class:`Shaper`, the impulse sequence (time-delay filter)
  ``sum_i A_i exp(-s T_i)``, and the classic shaper families (ZV, ZVD,
  ZVDD, MZV, the EI family, Singh-Vadali time-delay filters) and
  :func:`from_plant`, which designs one for a mode of a plant,
* validation of shaped commands with ``ct.forced_response``,
* plotting helpers that return ``ct.ControlPlot`` objects.

Frequencies are undamped natural frequencies in rad/s unless a function
says otherwise (``Hz=True`` selects hertz where offered).
"""

__version__ = "0.1.0"

from .analysis import MonteCarloResult, digitize_residuals, monte_carlo
from .bangbang import BangBangResult, bangbang_design, bangbang_parameterization
from .config import reset_defaults
from .engine import IntegrationEngine, ResidualEngine, terminal_state
from .exceptions import ConvergenceWarning, RoundingWarning, ShaperWarning
from .families import (
                       EI,
                       MZV,
                       SI,
                       UMZV,
                       UMZVD,
                       ZV,
                       ZVD,
                       ZVDD,
                       ZVDDD,
                       MultiModeFilter,
                       ThreeHumpEI,
                       TimeDelayFilter,
                       TwoHumpEI,
                       ZVDn,
                       from_plant,
                       from_poles,
)
from .minimax import (
                       MinimaxResult,
                       StepParameterization,
                       minimax_design,
                       worst_case,
                       worst_residual,
)
from .plant import Gaussian, MechanicalSystem, UncertainPlant, residual_model
from .plot import (
                       impulse_plot,
                       monte_carlo_plot,
                       profile_plot,
                       residual_plot,
                       residual_vibration_plot,
                       response_plot,
)
from .profile import BangBang
from .residual import mode_residual_vibration, residual_energy, residual_energy_gradient
from .response import ResidualResponse, residual_response
from .shaper import Shaper
from .simulate import bangbang_response, measured_residual_vibration, shaped_response
from .sweep import design_sweep, map_chunks

__all__ = [
    "reset_defaults", "ShaperWarning", "RoundingWarning",
    "ConvergenceWarning", "Shaper", "MechanicalSystem", "UncertainPlant",
    "Gaussian", "residual_model", "ResidualEngine", "IntegrationEngine",
    "terminal_state", "residual_energy", "residual_energy_gradient",
    "mode_residual_vibration", "residual_response", "ResidualResponse",
    "shaped_response", "measured_residual_vibration", "impulse_plot",
    "residual_vibration_plot", "response_plot", "residual_plot",
    "profile_plot", "ZV", "ZVD", "ZVDD", "ZVDDD", "ZVDn", "MZV",
    "TimeDelayFilter", "EI", "TwoHumpEI", "ThreeHumpEI", "from_plant",
    "minimax_design", "MinimaxResult", "StepParameterization", "worst_case",
    "worst_residual",
    "BangBang", "BangBangResult", "bangbang_design",
    "bangbang_parameterization", "bangbang_response", "design_sweep",
    "map_chunks", "SI", "UMZV", "UMZVD", "from_poles", "MultiModeFilter",
    "monte_carlo", "MonteCarloResult", "digitize_residuals",
    "monte_carlo_plot"
]
