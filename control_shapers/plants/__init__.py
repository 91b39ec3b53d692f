"""Plants: :class:`MechanicalSystem`, :class:`UncertainPlant` over a box of
uncertain parameters (optionally :class:`Gaussian`-weighted), and the rule
for the modes of a plant that ring (:func:`ringing_modes`,
:func:`modal_weight`)."""

from . import mechanical, modes, uncertain
from .mechanical import *
from .modes import *
from .uncertain import *

__all__ = [
    *mechanical.__all__,
    *uncertain.__all__,
    *modes.__all__,
]
