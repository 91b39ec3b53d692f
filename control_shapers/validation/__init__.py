"""Validation and studies: exact simulation with ``ct.forced_response``,
the control profiles of designs, Monte Carlo and digitisation studies,
and sweeps on any executor."""

from . import analysis, profile, simulate, sweep
from .analysis import *
from .profile import *
from .simulate import *
from .sweep import *

__all__ = [
    *simulate.__all__,
    *analysis.__all__,
    *profile.__all__,
    *sweep.__all__,
]
