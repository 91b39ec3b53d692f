"""Pole-cancelling shapers: ZV, ZVD^n, MZV and the Singh-Vadali filter.

The zero-vibration family and the time-delay filter of the paper's
Eqs. (1)-(5), all closed forms in the mode's undamped natural frequency
``wn`` (rad/s) and damping ratio ``zeta``.
"""

import numpy as np

from .. import _validate
from ._modal import _damped_half_period_and_ratio, _design_frequency, _ModalShaper

__all__ = ["ZV", "ZVD", "ZVDD", "ZVDDD", "ZVDn", "MZV", "TimeDelayFilter"]


class ZVDn(_ModalShaper):
    r"""Zero-vibration shaper with ``n`` zero derivatives (ZV-D^n).

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``ZVDn.from_hz(fn, ...)``.

    The ``n + 1``-fold cascade of :class:`ZV` (``n = num_derivatives``):
    residual vibration and its first ``n`` derivatives with respect to the
    frequency vanish at the design mode.  Amplitudes :math:`\binom{n+1}{i}
    K^i` (normalised to sum 1) at times :math:`i T_d / 2`, :math:`i = 0, \ldots, n+1`,
    with :math:`K = e^{-\zeta \pi / \sqrt{1 - \zeta^2}}`.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    num_derivatives : int, optional
        Number ``n`` of zero derivatives, >= 0 (0 gives :class:`ZV`).
        Default 1.
    name : str, optional
        Name for printouts and legends; default ``'ZVD^n'``-style.

    Attributes
    ----------
    wn : float
        Undamped natural frequency, rad/s.
    zeta : float
        Damping ratio.
    num_derivatives : int
        Number of zero derivatives.

    Notes
    -----
    :math:`T_d = 2\pi / \omega_d` is the damped period,
    :math:`\omega_d = \omega_n \sqrt{1 - \zeta^2}` the damped natural
    frequency; the duration is :math:`(n + 1) T_d / 2`.

    Examples
    --------
    >>> import control_shapers as cs
    >>> zvdd = cs.ZVDn(1.0, num_derivatives=2)
    >>> zvdd.amplitudes
    array([0.125, 0.375, 0.375, 0.125])
    >>> zvdd == cs.ZV(1.0) ** 3
    True
    """

    def __init__(self, wn, zeta=0.0, num_derivatives=1, *, name=None):
        wn = _design_frequency(wn)
        zeta = _validate.damping_ratio(zeta)
        n = _validate.count(num_derivatives, "num_derivatives", minimum=0)
        half_period, ratio = _damped_half_period_and_ratio(wn, zeta)
        index = np.arange(n + 2)
        # Binomial coefficients C(n+1, i), exact in floating point.
        binomial = np.ones(n + 2)
        for i in range(1, n + 2):
            binomial[i] = binomial[i - 1] * (n + 2 - i) / i
        weights = binomial * ratio ** index
        default = "ZV" if n == 0 else "ZV" + "D" * n if n <= 3 else f"ZVD^{n}"
        super().__init__(weights / weights.sum(), index * half_period, wn,
                         zeta, name=default if name is None else name)
        self._num_derivatives = n

    @property
    def num_derivatives(self):
        """Number of zero derivatives of the residual vibration."""
        return self._num_derivatives


class ZV(ZVDn):
    r"""Zero-vibration (ZV) shaper: two impulses half a damped period apart.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``ZV.from_hz(fn, ...)``.

    Amplitudes ``[1, K] / (1 + K)`` with
    :math:`K = e^{-\zeta \pi / \sqrt{1 - \zeta^2}}` at times :math:`0, T_d / 2`,
    :math:`T_d = 2\pi / \omega_d` the damped period,
    :math:`\omega_d = \omega_n \sqrt{1 - \zeta^2}`.
    The residual vibration of the design mode is zero.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    name : str, optional
        Name for printouts and legends; default ``'ZV'``.

    See Also
    --------
    TimeDelayFilter : the same filter as Singh and Vadali derive it.

    Examples
    --------
    The nonrobust filter of Singh's spring-mass-dashpot example
    (``wn = 1`` rad/s, ``zeta = 0.1``), Eq. (39):
    :math:`0.5783 + 0.4217 e^{-3.1574 s}`.

    >>> import control_shapers as cs
    >>> zv = cs.ZV(1.0, 0.1)
    >>> zv.amplitudes.round(4), zv.times.round(4)
    (array([0.5783, 0.4217]), array([0.    , 3.1574]))
    """

    def __init__(self, wn, zeta=0.0, *, name=None):
        super().__init__(wn, zeta, num_derivatives=0, name=name)


class ZVD(ZVDn):
    """ZVD shaper: three impulses, zero vibration and zero slope.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``ZVD.from_hz(fn, ...)``.

    Equal to ``ZV(wn, zeta) ** 2``: amplitudes :math:`[1, 2K, K^2]`
    normalised, at times :math:`0, T_d/2, T_d` (:math:`T_d` damped period); see
    :class:`ZVDn`.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    name : str, optional
        Name for printouts and legends; default ``'ZVD'``.

    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.ZVD(1.0).amplitudes
    array([0.25, 0.5 , 0.25])
    """

    def __init__(self, wn, zeta=0.0, *, name=None):
        super().__init__(wn, zeta, num_derivatives=1, name=name)


class ZVDD(ZVDn):
    """ZVDD shaper: four impulses, ``ZV(wn, zeta) ** 3``; see :class:`ZVDn`.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``ZVDD.from_hz(fn, ...)``.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    name : str, optional
        Name for printouts and legends; default ``'ZVDD'``.

    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.ZVDD.from_hz(1.0).duration
    1.5
    """

    def __init__(self, wn, zeta=0.0, *, name=None):
        super().__init__(wn, zeta, num_derivatives=2, name=name)


class ZVDDD(ZVDn):
    """ZVDDD shaper: five impulses, ``ZV(wn, zeta) ** 4``; see :class:`ZVDn`.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``ZVDDD.from_hz(fn, ...)``.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    name : str, optional
        Name for printouts and legends; default ``'ZVDDD'``.

    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.ZVDDD(1.0).amplitudes * 16
    array([1., 4., 6., 4., 1.])
    """

    def __init__(self, wn, zeta=0.0, *, name=None):
        super().__init__(wn, zeta, num_derivatives=3, name=name)


class TimeDelayFilter(ZVDn):
    r"""Singh-Vadali time-delay filter and its `order`-fold cascade.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``TimeDelayFilter.from_hz(fn, ...)``.

    The single filter (paper Eqs. 1-5) cancels the mode's poles
    :math:`s = -\zeta \omega_n \pm j \omega_n \sqrt{1 - \zeta^2}`:

    :math:`(A_0 + e^{-s T}) / (A_0 + 1)`, :math:`A_0 = e^{\zeta \pi / \sqrt{1 -
    \zeta^2}}`,
    :math:`T = \pi / (\omega_n \sqrt{1 - \zeta^2})` (half the damped period).

    ``order`` cascaded copies are the robust filter (``order=2``: zero
    residual vibration and zero derivative, paper Eq. 40).  The filter of
    order ``m`` equals ``ZVDn(wn, zeta, num_derivatives=m-1)``.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    order : int, optional
        Number of cascaded single filters, >= 1.  Default 1.
    name : str, optional
        Name for printouts and legends; default ``'TDF'`` or
        ``'TDF^order'``.

    Attributes
    ----------
    wn : float
        Undamped natural frequency, rad/s.
    zeta : float
        Damping ratio.
    delay : float
        The single filter's delay ``T`` in seconds.
    order : int
        Number of cascaded single filters.

    Notes
    -----
    The paper prints Eq. (40) as :math:`0.3344 + 0.4877 e^{-3.1574 s}
    + 0.1788 e^{-6.3148 s}`; those amplitudes sum to 1.0009.  The exact
    cascade of Eq. (39) with itself has last amplitude
    :math:`0.4217^2 = 0.1778` (0.17783), which is what this class returns.

    Examples
    --------
    >>> import control_shapers as cs
    >>> tdf = cs.TimeDelayFilter(1.0, 0.1, order=2)
    >>> tdf.amplitudes.round(4), tdf.times.round(4)
    (array([0.3344, 0.4877, 0.1778]), array([0.    , 3.1574, 6.3148]))
    >>> tdf.cascade(2).order
    4
    """

    def __init__(self, wn, zeta=0.0, *, order=1, name=None):
        order = _validate.count(order, "order", minimum=1)
        default = "TDF" if order == 1 else f"TDF^{order}"
        super().__init__(wn, zeta, num_derivatives=order - 1,
                         name=default if name is None else name)
        self._order = order
        self._delay, _ = _damped_half_period_and_ratio(self.wn, self.zeta)

    @property
    def delay(self):
        """Delay ``T`` of the single filter in seconds (half damped period)."""
        return self._delay

    @property
    def order(self):
        """Number of cascaded single filters."""
        return self._order

    def cascade(self, num):
        """Return `num` copies of this filter in cascade.

        Parameters
        ----------
        num : int
            Number of copies, >= 1.

        Returns
        -------
        TimeDelayFilter
            The filter of order ``num * self.order`` for the same mode.

        Examples
        --------
        >>> import control_shapers as cs
        >>> cs.TimeDelayFilter(1.0).cascade(3) == cs.ZVDD(1.0)
        True
        """
        num = _validate.count(num, "num", minimum=1)
        return TimeDelayFilter(self.wn, self.zeta, order=num * self.order)


class MZV(_ModalShaper):
    r"""Modified zero-vibration (MZV) shaper: impulses 3/8 damped period apart.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``MZV.from_hz(fn, ...)``.

    Three impulses at times :math:`0, 3 T_d / 8, 3 T_d / 4`
    (:math:`T_d = 2\pi / \omega_d` damped period,
    :math:`\omega_d = \omega_n \sqrt{1 - \zeta^2}`), shorter than ZVD's
    :math:`T_d`.  Amplitudes :math:`1 - 1/\sqrt2, \sqrt2 - 1, 1 - 1/\sqrt2`
    weighted by :math:`K^0, K^1, K^2` with :math:`K = e^{-0.75 \zeta \pi / \sqrt{1
    - \zeta^2}}` and normalised, which makes the residual vibration of the
    design mode exactly zero at any damping.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    name : str, optional
        Name for printouts and legends; default ``'MZV'``.

    Notes
    -----
    ``K`` is the decay of the free vibration over one impulse spacing
    :math:`3 T_d / 8`; the weights make the decay-compensated impulse vectors
    those of the undamped shaper, whose phasors :math:`3\pi / 4` apart sum
    to zero.

    Examples
    --------
    >>> import control_shapers as cs
    >>> mzv = cs.MZV(1.0)
    >>> mzv.amplitudes.round(4), mzv.times.round(4)
    (array([0.2929, 0.4142, 0.2929]), array([0.    , 2.3562, 4.7124]))
    """

    def __init__(self, wn, zeta=0.0, *, name=None):
        wn = _design_frequency(wn)
        zeta = _validate.damping_ratio(zeta)
        half_period, _ = _damped_half_period_and_ratio(wn, zeta)
        ratio = np.exp(-0.75 * zeta * np.pi / np.sqrt(1 - zeta ** 2))
        undamped = np.array([1 - 1 / np.sqrt(2), np.sqrt(2) - 1,
                             1 - 1 / np.sqrt(2)])
        weights = undamped * ratio ** np.arange(3)
        times = np.array([0.0, 0.75, 1.5]) * half_period
        super().__init__(weights / weights.sum(), times, wn, zeta,
                         name="MZV" if name is None else name)
