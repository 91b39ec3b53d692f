"""The classic input-shaper families, designed for one vibration mode.

Every class here is a :class:`~control_shapers.Shaper` whose constructor
designs it for a mode with undamped natural frequency ``wn`` (rad/s; a
frequency in hertz through the classmethod ``from_hz``, e.g.
``ZV.from_hz(45.0)``) and damping ratio ``zeta``:

* pole cancellation (:mod:`.zv`): :class:`ZV`, :class:`ZVD`,
  :class:`ZVDD`, :class:`ZVDDD`, the general :class:`ZVDn`, the
  Singh-Vadali :class:`TimeDelayFilter` and the shorter :class:`MZV`;
* extra insensitive (:mod:`.ei`): :class:`EI`, :class:`TwoHumpEI`,
  :class:`ThreeHumpEI`, defined by exact residual-vibration conditions
  solved numerically (no curve fits);
* specified insensitivity (:mod:`.insensitive`): :class:`SI`, the
  shortest positive shaper with ``V <= vtol`` over a whole band
  (optionally a damping range);
* unity-magnitude (negative) shapers for on-off actuators
  (:mod:`.unity`): :class:`UMZV`, :class:`UMZVD`;
* multi-mode time-delay filters cancelling several pole pairs
  (paper Eqs. 6-7, :mod:`.multimode`): :func:`from_poles`, returning a
  :class:`MultiModeFilter`.

:func:`from_plant` (:mod:`.plant_modes`; also ``ZV.from_plant`` etc.)
designs a shaper for a mode of a python-control system; the modes are
those of :func:`control_shapers.plants._poles.underdamped_modes`.

All shapers have amplitudes summing to 1 and their first impulse at 0 s.
"""

from . import ei, insensitive, multimode, plant_modes, unity, zv

# The public names, re-exported; __all__ below is built from the modules'.
from .ei import EI, ThreeHumpEI, TwoHumpEI  # noqa: F401
from .insensitive import SI  # noqa: F401
from .multimode import MultiModeFilter, from_poles  # noqa: F401
from .plant_modes import from_plant  # noqa: F401
from .unity import UMZV, UMZVD  # noqa: F401
from .zv import MZV, ZV, ZVD, ZVDD, ZVDDD, TimeDelayFilter, ZVDn  # noqa: F401

__all__ = [name for module in (zv, ei, plant_modes, unity, insensitive,
                               multimode)
           for name in module.__all__]
