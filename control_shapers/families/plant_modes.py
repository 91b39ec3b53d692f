"""Shapers designed for a mode of a python-control system: from_plant."""

from ._modal import _plant_mode
from .zv import ZV

__all__ = ["from_plant"]


def from_plant(sys, shaper=ZV, mode=0, **kwargs):
    """Design a shaper for an underdamped mode of a python-control system.

    The modes come from ``ct.damp(sys)``: every complex pole pair with
    damping ratio in [0, 1) (undamped oscillatory poles included),
    repeated pairs counted once, sorted by undamped natural frequency.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        The plant; transfer functions must be SISO.  For a discrete-time
        system the modes are the continuous-time equivalents ``ct.damp``
        returns (``s = log(z) / dt``).
    shaper : type, optional
        The shaper class, called as ``shaper(wn, zeta, **kwargs)``;
        default :class:`ZV`.
    mode : int, optional
        Index of the mode in order of increasing undamped natural
        frequency; default 0 (the slowest).
    **kwargs
        Further arguments of the shaper class (``vtol``, ``n``, ``name``,
        ...).

    Returns
    -------
    Shaper
        ``shaper(wn, zeta, **kwargs)`` for the chosen mode (`wn` in rad/s).

    Raises
    ------
    TypeError
        If `sys` is not a StateSpace or TransferFunction, or `mode` is not
        an integer.
    control.ControlMIMONotImplemented
        If `sys` is a MIMO transfer function (pass a StateSpace).
    ValueError
        If `sys` has no underdamped mode or `mode` is out of range.

    Examples
    --------
    >>> import control as ct
    >>> import control_shapers as cs
    >>> plant = ct.tf([1], [1, 0.2, 1])
    >>> zv = cs.from_plant(plant)
    >>> zv.wn, round(zv.zeta, 12)
    (1.0, 0.1)
    >>> cs.ZVD.from_plant(plant).name
    'ZVD'
    """
    wn, zeta = _plant_mode(sys, mode, kwargs)
    return shaper(wn, zeta, **kwargs)
