"""The base of the single-mode shaper families and mode selection from a plant.

:class:`_ModalShaper` is a :class:`~control_shapers.Shaper` that remembers
the mode it was designed for (``wn`` in rad/s, ``zeta``) and can be built
for a mode of a python-control system (``ZV.from_plant(sys)``).  The modes
of a plant are those of :func:`control_shapers._modes.underdamped_modes`.
"""

import numpy as np

import control as ct

from .. import _validate
from .._modes import SAME_MODE_RTOL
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


# Repeated poles come out of the eigenvalue solver split by about
# eps**(1/multiplicity); pairs this close (relative) are one mode.
_SAME_MODE_RTOL = SAME_MODE_RTOL


def _underdamped_modes(sys):
    """Distinct ``(wn, zeta)`` of the oscillatory pole pairs, by wn."""
    wn, zeta, poles = ct.damp(sys, doprint=False)
    # One pole of each conjugate pair (positive imaginary part); for a
    # discrete system ct.damp maps the poles to the continuous plane, so
    # the sign of the imaginary part of the z-plane pole still pairs them.
    keep = (np.imag(poles) > 0) & (zeta < 1) & (wn > 0)
    modes = []
    for w, z in sorted(zip(wn[keep], np.maximum(zeta[keep], 0.0))):
        if (modes and w - modes[-1][0] <= _SAME_MODE_RTOL * w
                and abs(z - modes[-1][1]) <= _SAME_MODE_RTOL):
            continue
        modes.append((float(w), float(z)))
    return modes


def _plant_mode(sys, mode, kwargs):
    """``(wn, zeta)`` of mode number `mode` of `sys`, arguments checked.

    `kwargs` are the shaper's own arguments, checked for ``Hz`` (a plant's
    frequencies are in rad/s).
    """
    if "Hz" in kwargs:
        raise TypeError("unrecognized keyword(s): Hz (from_plant uses the "
                        "plant's frequencies in rad/s)")
    sys = _validate.statespace(sys)
    mode = _validate.count(mode, "mode", minimum=0)
    modes = _underdamped_modes(sys)
    if not modes:
        raise ValueError("sys has no underdamped mode (no complex pole pair "
                         "with damping ratio in [0, 1))")
    if mode >= len(modes):
        raise ValueError(f"mode must be in [0, {len(modes) - 1}] (sys has "
                         f"{len(modes)} underdamped mode(s)), got {mode}")
    return modes[mode]
