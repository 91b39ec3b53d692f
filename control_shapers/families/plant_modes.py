"""Shapers designed for a mode of a plant: from_plant."""

from .. import _validate
from ._modal import _plant_mode
from .zv import ZV

__all__ = ["from_plant"]


def from_plant(plant, shaper=ZV, mode=None, **kwargs):
    r"""Design a shaper for an underdamped mode of a python-control system.

    The modes are the complex pole pairs of `plant`, as ``ct.damp(plant)``
    reports them: a pole ``s`` with :math:`\operatorname{Im} s > 10^{-9} \max(1, |s|)`
    (one of
    each conjugate pair) is a mode of undamped natural frequency
    :math:`|s|` (rad/s) and damping ratio :math:`-\operatorname{Re} s / |s|` (undamped
    poles
    included), repeated pairs (within :math:`10^{-5} |s|`) counted once, sorted
    by undamped natural frequency and then damping ratio.  The same rule
    selects the poles of :func:`from_poles`.

    Parameters
    ----------
    plant : control.StateSpace, control.TransferFunction or MechanicalSystem
        The plant; transfer functions must be SISO.  For a discrete-time
        system the modes are the continuous-time equivalents ``ct.damp``
        returns (:math:`s = \log(z) / \Delta t`); a real :math:`z` (a negative one too)
        is no mode.
    shaper : type, optional
        The shaper class, called as ``shaper(wn, zeta, **kwargs)``;
        default :class:`ZV`.
    mode : int or {'least_damped', 'most_resonant'}, optional
        Index of the mode in order of increasing undamped natural
        frequency; default the slowest of the modes that ring (damping
        ratio ``<= shapers.ring_zeta``, or the slowest mode if none is
        that lightly damped: the rule of
        :func:`~control_shapers.ringing_modes`, so that a closed loop's
        well-damped servo pair is passed over); 'least_damped': the mode
        of smallest damping ratio; 'most_resonant': the mode of largest
        resonance peak relative to the DC gain, :math:`|H(j \omega_d)| / |H(0)|` at
        its damped natural frequency ``wd`` (rad/s), with the integrators
        of a plant with poles at the origin removed (:math:`s^p H(s)`) and the
        largest singular value for several inputs or outputs.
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
        If `plant` is not a StateSpace, TransferFunction or
        MechanicalSystem, `shaper` is not callable, or `mode` is not an
        integer.
    control.ControlMIMONotImplemented
        If `plant` is a MIMO transfer function (pass a StateSpace).
    ValueError
        If `plant` has no underdamped mode, `mode` is out of range, or the
        chosen mode is unstable (damping ratio < 0).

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
    if not callable(shaper):
        raise TypeError("shaper must be a shaper class (callable), got "
                        f"{type(shaper).__name__}")
    _validate.check_kwargs(kwargs, shaper)
    wn, zeta = _plant_mode(plant, mode)
    return shaper(wn, zeta, **kwargs)
