"""The value types: the impulse sequence :class:`Shaper` (with its
python-control protocol and its JSON and C serialisation) and the bang-bang
command :class:`BangBang`; the
:class:`ScheduledShaper` of a scheduling variable's cells."""

from . import profile, scheduled, shaper, smoother
from .profile import *
from .scheduled import *
from .shaper import *
from .smoother import *

__all__ = [
    *shaper.__all__,
    *profile.__all__,
    *scheduled.__all__,
    *smoother.__all__,
]
