"""Every ``*_plot`` function: each draws a data object and returns a
``ct.ControlPlot``."""

from . import compare, figures
from .compare import *
from .figures import *

__all__ = [
    *figures.__all__,
    *compare.__all__,
]
