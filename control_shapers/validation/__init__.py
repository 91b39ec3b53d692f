"""Validation and studies: exact simulation with ``ct.forced_response``,
Monte Carlo and digitisation studies, and sweeps on any executor."""

from . import analysis, simulate, sweep
from .analysis import *
from .simulate import *
from .sweep import *

__all__ = [
    *simulate.__all__,
    *analysis.__all__,
    *sweep.__all__,
]
