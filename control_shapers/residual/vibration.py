"""Residual vibration of shapers over a band of mode frequencies.

:func:`residual_vibration_response` evaluates the classic residual
vibration ratio (:meth:`Shaper.residual_vibration
<control_shapers.Shaper.residual_vibration>`) of several shapers over a
range of undamped natural frequencies and returns a
:class:`ResidualVibrationResponse`, whose
:meth:`~ResidualVibrationResponse.plot` draws it with
:func:`~control_shapers.residual_vibration_plot` (the python-control
response/plot pattern).
"""

import control as ct
import numpy as np

from .. import _validate
from ..shapers.shaper import Shaper
from ._equal import same_fields

__all__ = ["residual_vibration_response", "ResidualVibrationResponse"]

_OMEGA_LIMITS = (0.25, 2.0)     # default frequency range, times wn
_OMEGA_NUM = 500                # default number of frequencies


class ResidualVibrationResponse:
    """Residual vibration ratio of several shapers against mode frequency.

    Created by :func:`residual_vibration_response`; :meth:`plot` draws it
    with :func:`~control_shapers.residual_vibration_plot`.

    Parameters
    ----------
    omega : ndarray (nomega,)
        Undamped natural frequencies of the mode, rad/s.
    wn : float
        Nominal (modelled) undamped natural frequency, rad/s.
    zeta : float
        Damping ratio of the mode at every frequency.
    values : ndarray (nshapers, nomega)
        Residual vibration ratio ``V(omega, zeta)`` of each shaper.
    labels : list of str
        Name of each shaper.
    """

    def __init__(self, omega, wn, zeta, values, labels):
        self.omega = omega
        self.wn = wn
        self.zeta = zeta
        self.values = values
        self.labels = list(labels)

    def plot(self, *args, **kwargs):
        """Draw with :func:`~control_shapers.residual_vibration_plot`.

        Parameters
        ----------
        *args, **kwargs
            Passed to :func:`~control_shapers.residual_vibration_plot`.

        Returns
        -------
        control.ControlPlot
            The plot.
        """
        from ..plot import residual_vibration_plot  # noqa: PLC0415
        return residual_vibration_plot(self, *args, **kwargs)

    def __eq__(self, other):
        """Field by field, arrays by value (NaN equal to NaN): a pickled or
        deep-copied object equals its original."""
        return same_fields(self, other)

    __hash__ = None

    def __repr__(self):
        return (f"ResidualVibrationResponse({len(self.labels)} shaper(s), "
                f"{self.omega.size} frequencies, zeta={self.zeta:g})")


def _omega_grid(wn, omega, omega_limits, omega_num):
    """The frequencies (rad/s) from `omega` or `omega_limits`/`omega_num`."""
    if omega is not None:
        if omega_limits is not None or omega_num is not None:
            raise ct.ControlArgument(
                "give either omega or omega_limits/omega_num, not both")
        return _validate.frequency_vector(omega, "omega")
    if omega_limits is None:
        low, high = _OMEGA_LIMITS[0] * wn, _OMEGA_LIMITS[1] * wn
    else:
        try:
            low, high = (float(x) for x in omega_limits)
        except (TypeError, ValueError):
            raise ValueError(
                "omega_limits must be a pair (low, high) of frequencies"
            ) from None
        if not (0 < low < high < np.inf):
            raise ValueError(f"omega_limits must satisfy 0 < low < high, "
                             f"got {omega_limits}")
    num = _OMEGA_NUM if omega_num is None else _validate.grid_count(
        omega_num, "omega_num")
    return np.linspace(low, high, num)


def residual_vibration_response(shapers, wn, zeta=0.0, *, omega=None,
                                omega_limits=None, omega_num=None):
    r"""Residual vibration ratio of shapers over a band of mode frequencies.

    Evaluates ``V(w, zeta)`` of :meth:`Shaper.residual_vibration
    <control_shapers.Shaper.residual_vibration>` for the mode
    :math:`w^2 / (s^2 + 2 \zeta w s + w^2)` over a range of undamped natural
    frequencies ``w`` at fixed damping ratio `zeta`.

    Parameters
    ----------
    shapers : Shaper or list of Shaper
        The shapers.
    wn : float
        Nominal (modelled) undamped natural frequency in rad/s; it sets
        the default range (and the scale of a normalized plot axis).
    zeta : float
        Damping ratio of the mode, in [0, 1), for every frequency.
    omega : array_like, optional
        Undamped natural frequencies to evaluate, rad/s.
    omega_limits : (float, float), optional
        Range of undamped natural frequencies, rad/s, default
        ``(0.25 wn, 2 wn)``; sampled linearly.
    omega_num : int, optional
        Number of frequencies in `omega_limits`, default 500.

    Returns
    -------
    ResidualVibrationResponse
        The ratio of every shaper at every frequency, with ``.plot()``.

    Raises
    ------
    TypeError
        If a shaper is not a :class:`~control_shapers.Shaper`.
    control.ControlArgument
        If `omega` is given together with `omega_limits` or `omega_num`.

    Examples
    --------
    >>> import numpy as np
    >>> import control_shapers as cs
    >>> zv = cs.Shaper([0.5, 0.5], [0, np.pi], name='ZV')
    >>> resp = cs.residual_vibration_response(zv, 1.0, omega=[1.0, 2.0])
    >>> np.round(resp.values, 6)
    array([[0., 1.]])
    """
    items = list(shapers) if isinstance(shapers, (list, tuple)) else [shapers]
    if not items:
        raise ValueError("shapers must not be empty")
    for item in items:
        if not isinstance(item, Shaper):
            raise TypeError("shapers must be a Shaper or a list of them, "
                            f"got {type(item).__name__}")
    wn = _validate.positive(wn, "wn")
    zeta = _validate.damping_ratio(zeta)
    omega = _omega_grid(wn, omega, omega_limits, omega_num)
    values = np.stack([s.residual_vibration(omega, zeta) for s in items])
    labels = [s.name or f"shaper[{k}]" for k, s in enumerate(items)]
    return ResidualVibrationResponse(omega, wn, zeta, values, labels)
