"""The base of the single-mode shaper families and mode selection from a plant.

:class:`_ModalShaper` is a :class:`~control_shapers.Shaper` that remembers
the mode it was designed for (``wn`` in rad/s, ``zeta``) and can be built
for a mode of a plant (``ZV.from_plant(plant)``).  The modes
of a plant are those of :func:`control_shapers.plants._poles.underdamped_modes`,
the default one the slowest that rings (:func:`~control_shapers.ringing_modes`).
"""


import control as ct
import numpy as np

from .. import _validate
from ..plants._adapt import as_statespace
from ..plants._poles import choose_mode, underdamped_modes
from ..plants.modes import _mode_share, _ringing_index
from ..shapers.shaper import Shaper

__all__ = []

# Undamped natural frequencies the constructors accept (rad/s): far beyond
# any structure, and inside it the impulse times (about pi / wn) and
# wn**2 stay well within the floating-point range.
_WN_RANGE = (1e-100, 1e100)
# A zero of the plant this close (relative) to a mode's pole cancels it.
_CANCEL_RTOL = 1e-6


def _design_frequency(wn, name="wn"):
    """The design mode's undamped natural frequency in rad/s, checked."""
    wn = _validate.natural_frequency(wn, name=name)
    low, high = _WN_RANGE
    if not low <= wn <= high:
        raise ValueError(f"{name} must be in [{low:g}, {high:g}] rad/s, got "
                         f"{wn:g} rad/s")
    return wn


def _hz_to_rad(fn, name="fn"):
    """A natural frequency in hertz, checked, in rad/s."""
    return 2 * np.pi * _validate.positive(fn, name)


def _damped_half_period_and_ratio(wn, zeta):
    r"""Half the damped period ``pi / wd`` (s) and the decay over it.

    The ratio :math:`K = e^{-\zeta \pi / \sqrt{1 - \zeta^2}}` is how much the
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
    def from_hz(cls, fn, *args, **kwargs):
        """Design the shaper for a mode whose natural frequency is in hertz.

        ``cls.from_hz(fn, ...)`` is ``cls(2 * np.pi * fn, ...)``: the
        constructors take the undamped natural frequency `wn` in rad/s.

        Parameters
        ----------
        fn : float
            Undamped natural frequency of the mode in hertz, > 0.
        *args, **kwargs
            The constructor's other arguments (``zeta``, ``vtol``,
            ``name``, ...).

        Returns
        -------
        Shaper
            The shaper of this class; its ``wn`` is in rad/s.

        Examples
        --------
        >>> import control_shapers as cs
        >>> zv = cs.ZV.from_hz(45.0)
        >>> round(zv.wn, 4), round(zv.duration * 1e3, 4)
        (282.7433, 11.1111)
        """
        _validate.check_kwargs(kwargs, cls)
        return cls(_hz_to_rad(fn), *args, **kwargs)

    @classmethod
    def from_plant(cls, plant, mode=None, **kwargs):
        """Design this shaper for an underdamped mode of `plant`.

        Same as ``from_plant(plant, shaper=cls, mode=mode, **kwargs)``;
        see :func:`~control_shapers.from_plant` for the modes of a plant.

        Parameters
        ----------
        plant : control.StateSpace, control.TransferFunction or MechanicalSystem
            The plant; transfer functions must be SISO.
        mode : int or {'least_damped', 'most_resonant'}, optional
            Which mode (default the slowest of the modes that ring); see
            :func:`~control_shapers.from_plant`.
        **kwargs
            The constructor's other arguments (``vtol``, ``name``, ...);
            an unknown keyword raises ``TypeError``.

        Returns
        -------
        Shaper
            The shaper of this class for the mode (its ``wn`` in rad/s).

        Examples
        --------
        >>> import control as ct
        >>> import control_shapers as cs
        >>> zvd = cs.ZVD.from_plant(ct.tf([4], [1, 0.4, 4]))
        >>> zvd.wn, round(zvd.zeta, 12)
        (2.0, 0.1)
        """
        _validate.check_kwargs(kwargs, cls)
        wn, zeta = _plant_mode(plant, mode)
        return cls(wn, zeta, **kwargs)


def _plant_mode(plant, mode):
    """``(wn, zeta)`` of mode number `mode` of `plant`, arguments checked."""
    sys = as_statespace(plant, "plant")
    by_default = mode is None
    if not (by_default or isinstance(mode, str)):
        mode = _validate.count(mode, "mode", minimum=0)
    modes = underdamped_modes(sys)
    if not modes:
        raise ValueError("plant has no underdamped mode (no complex pole pair "
                         "with damping ratio in [0, 1))")
    if by_default:
        # The slowest of the modes that ring (the package's one rule): a
        # closed loop's well-damped servo pair is not one of them.
        wn_all, zeta_all = np.array(modes).T
        mode = int(_ringing_index(
            wn_all, zeta_all, share=_mode_share(sys, wn_all, zeta_all))[0])
    else:
        # An index, 'least_damped' or 'most_resonant' (see from_plant).
        mode = choose_mode(sys, mode, modes)
    wn, zeta = modes[mode]
    if zeta < 0:
        # A shaper designed for it would silently assume another plant.
        raise ValueError(f"mode {mode} of the plant is unstable (wn={wn:.4g} "
                         f"rad/s, damping ratio {zeta:.4g} < 0): no shaper "
                         "can be designed for it")
    _check_not_cancelled(sys, mode, wn, zeta)
    return wn, zeta


def _check_not_cancelled(sys, mode, wn, zeta):
    """Refuse a SISO mode cancelled by a zero (it does not vibrate)."""
    if sys.ninputs != 1 or sys.noutputs != 1:
        return
    pole = complex(-zeta * wn, wn * np.sqrt(1 - zeta ** 2))
    zeros = np.asarray(ct.zeros(sys), dtype=complex)
    if sys.isdtime(strict=True) and zeros.size:
        # The mapping of the poles (s = log(z) / dt), applied to the zeros.
        zeros = np.log(zeros[zeros != 0]) / sys.dt
    near = np.abs(zeros - pole) <= _CANCEL_RTOL * abs(pole)
    if np.any(near):
        raise ValueError(
            f"mode {mode} of the plant (wn={wn:.4g} rad/s, zeta={zeta:.4g}) is "
            f"cancelled by a zero at {zeros[near][0]:.6g}: it does not "
            "appear in the output; remove it (ct.minreal) or choose another "
            "mode")
