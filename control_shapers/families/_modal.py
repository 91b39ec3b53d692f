"""The base of the single-mode shaper families and mode selection from a plant.

:class:`_ModalShaper` is a :class:`~control_shapers.Shaper` that remembers
the mode it was designed for (``wn`` in rad/s, ``zeta``) and can be built
for a mode of a python-control system (``ZV.from_plant(sys)``).  The modes
of a plant are those of :func:`control_shapers._modes.underdamped_modes`.
"""

import numpy as np

from .. import _validate
from .._modes import choose_mode, underdamped_modes
from ..shaper import Shaper

__all__ = []


def _damped_half_period_and_ratio(wn, zeta):
    """Half the damped period ``pi / wd`` (s) and the decay over it.

    The ratio ``K = exp(-zeta pi / sqrt(1 - zeta**2))`` is how much the
    mode's free vibration shrinks in half a damped period.
    """
    root_1mz2 = np.sqrt(1 - zeta ** 2)
    return np.pi / (wn * root_1mz2), np.exp(-zeta * np.pi / root_1mz2)


class _ModalShaper(Shaper):
    """A shaper designed for one mode; holds its design parameters."""

    def __init__(self, amplitudes, times, wn, zeta, *, name):
        super().__init__(amplitudes, times, name=name)
        self._wn = wn
        self._zeta = zeta
        self._zeros_at = np.array(
            [complex(-zeta * wn, wn * np.sqrt(1 - zeta ** 2))])

    @property
    def wn(self):
        """Undamped natural frequency of the design mode, rad/s."""
        return self._wn

    @property
    def zeta(self):
        """Damping ratio of the design mode."""
        return self._zeta

    @classmethod
    def from_plant(cls, sys, mode=0, **kwargs):
        """Design this shaper for an underdamped mode of `sys`.

        Same as ``from_plant(sys, shaper=cls, mode=mode, **kwargs)``; see
        :func:`~control_shapers.from_plant`.
        """
        wn, zeta = _plant_mode(sys, mode, kwargs)
        return cls(wn, zeta, **kwargs)


# The mode rule of the package (documented in _modes); kept under its old
# name for the tests and users that reached it here.
_underdamped_modes = underdamped_modes


def _plant_mode(sys, mode, kwargs):
    """``(wn, zeta)`` of mode number `mode` of `sys`, arguments checked.

    `kwargs` are the shaper's own arguments, checked for ``Hz`` (a plant's
    frequencies are in rad/s).
    """
    if "Hz" in kwargs:
        raise TypeError("unrecognized keyword(s): Hz (from_plant uses the "
                        "plant's frequencies in rad/s)")
    sys = _validate.statespace(sys)
    if not isinstance(mode, str):
        mode = _validate.count(mode, "mode", minimum=0)
    modes = underdamped_modes(sys)
    if not modes:
        raise ValueError("sys has no underdamped mode (no complex pole pair "
                         "with damping ratio in [0, 1))")
    # An index, 'least_damped' or 'most_resonant' (see from_plant).
    mode = choose_mode(sys, mode, modes)
    wn, zeta = modes[mode]
    if zeta < 0:
        # A shaper designed for it would silently assume another plant.
        raise ValueError(f"mode {mode} of sys is unstable (wn={wn:.4g} "
                         f"rad/s, damping ratio {zeta:.4g} < 0): no shaper "
                         "can be designed for it")
    return wn, zeta
