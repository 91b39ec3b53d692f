"""The closed-form residual engine (Van Loan and modal, batched over
parameter samples, with analytic gradients), the residual energy and
vibration functions, the residual response of designs over a box, and
the residual vibration of shapers over a band of frequencies."""

from . import energy, engine, response, vibration
from .energy import *
from .engine import *
from .response import *
from .vibration import *

__all__ = [
    *engine.__all__,
    *energy.__all__,
    *response.__all__,
    *vibration.__all__,
]
