"""Plants: :class:`MechanicalSystem`, :class:`UncertainPlant` over a box of
uncertain parameters (optionally :class:`Gaussian`-weighted), the uncertain
modal plant of estimated modes (:func:`uncertain_plant_from_modes`), and the
rule for the modes of a plant that ring (:func:`ringing_modes`,
:func:`modal_weight`)."""

from . import from_modes, mechanical, modes, uncertain
from .from_modes import *
from .mechanical import *
from .modes import *
from .uncertain import *

__all__ = [
    *mechanical.__all__,
    *uncertain.__all__,
    *from_modes.__all__,
    *modes.__all__,
]
