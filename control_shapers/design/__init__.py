"""The designers: minimax (residual energy), tolerance (the shortest filter
within a vibration tolerance), bang-bang switch times, shapers from
estimated modes, and the comparison of candidate shapers; their one result
type :class:`DesignResult` and the step parameterization
:class:`StepParameterization` the minimax and bang-bang designers share."""

from . import (
    bangbang,
    compare,
    from_modes,
    minimax,
    result,
    smoother,
    steps,
    tolerance,
)
from .bangbang import *
from .compare import *
from .from_modes import *
from .minimax import *
from .result import *
from .smoother import *
from .steps import *
from .tolerance import *

__all__ = [
    *result.__all__,
    *steps.__all__,
    *minimax.__all__,
    *tolerance.__all__,
    *bangbang.__all__,
    *from_modes.__all__,
    *compare.__all__,
    *smoother.__all__,
]
