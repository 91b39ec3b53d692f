"""The designers: minimax (residual energy), tolerance (the shortest filter
within a vibration tolerance), bang-bang switch times, shapers from
estimated modes, the comparison of candidate shapers, and scheduled
shapers over the cells of a scheduling variable; their one result
type :class:`DesignResult` and the step parameterization
:class:`StepParameterization` the minimax and bang-bang designers share."""

from . import (
    bangbang,
    compare,
    from_modes,
    minimax,
    result,
    scheduled,
    smoother,
    steps,
    tolerance,
)
from .bangbang import *
from .compare import *
from .from_modes import *
from .minimax import *
from .result import *
from .scheduled import *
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
    *scheduled.__all__,
    *smoother.__all__,
]
