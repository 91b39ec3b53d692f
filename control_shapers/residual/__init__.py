"""The closed-form residual engine (Van Loan and modal, batched over
parameter samples, with analytic gradients), the residual energy and
vibration functions, and the residual response of designs over a box."""

from . import energy, engine, response
from .energy import *
from .engine import *
from .response import *

__all__ = [
    *engine.__all__,
    *energy.__all__,
    *response.__all__,
]
