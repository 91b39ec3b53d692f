"""Uncertain plants from estimated modes: the modal plant whose box is the
modes' intervals.

Estimated modes (objects with ``wn_interval`` and ``zeta`` or
``zeta_interval``, such as the estimates of a modal fit; dicts with these
keys; or pairs ``(wn_interval, zeta)``) are validated into
:class:`ModeBand` records, and :func:`uncertain_plant_from_modes` builds
the uncertain modal plant whose box is their intervals, the input of
:func:`~control_shapers.minimax_design`.  Frequencies are undamped
natural frequencies in rad/s throughout.
"""

import numbers
from typing import NamedTuple

import control as ct
import numpy as np

from .. import _validate
from .mechanical import MechanicalSystem
from .uncertain import UncertainPlant

__all__ = ["ModeBand", "uncertain_plant_from_modes"]


class ModeBand(NamedTuple):
    """One estimated mode, as the design functions use it.

    Parameters
    ----------
    wn : float
        Estimated undamped natural frequency, rad/s.
    zeta : float
        Estimated damping ratio.
    wn_interval : (float, float)
        Interval of undamped natural frequencies (rad/s), after widening.
    zeta_interval : (float, float)
        Interval of damping ratios after widening (``(zeta, zeta)`` if the
        estimate gives none).
    participation : float
        Static deflection of the mode per unit command in the modal plant
        (the participations of all modes sum to 1).
    """

    wn: float
    zeta: float
    wn_interval: tuple
    zeta_interval: tuple
    participation: float


# -- modes ------------------------------------------------------------------
def _pair(value, name):
    """A pair of finite reals (TypeError for non-numbers)."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") \
            or len(value) != 2:
        raise TypeError(f"{name} must be a pair (low, high) of numbers, "
                        f"got {value!r}")
    return tuple(_validate.real_scalar(v, f"{name}[{i}]")
                 for i, v in enumerate(value))


def _is_number_pair(value):
    return (isinstance(value, (tuple, list, np.ndarray)) and len(value) == 2
            and all(isinstance(v, numbers.Real) for v in value))


def _is_single_mode(value):
    """A mode object, a dict, or a ``(wn_interval, zeta)`` pair."""
    if isinstance(value, dict) or hasattr(value, "wn_interval"):
        return True
    # A pair's first item is a pair of scalars (of any type, so that a bad
    # one gets a precise error); a list of pairs has pairs there.
    return (isinstance(value, (tuple, list)) and len(value) == 2
            and isinstance(value[0], (tuple, list, np.ndarray))
            and len(value[0]) == 2
            and all(np.ndim(v) == 0 for v in value[0])
            and np.ndim(value[1]) in (0, 1))


def _fields(mode, name):
    """(wn, wn_interval, zeta, zeta_interval, residue) of one mode."""
    if isinstance(mode, dict):
        get = mode.get
    elif hasattr(mode, "wn_interval"):
        def get(key):
            return getattr(mode, key, None)
    elif _is_single_mode(mode):
        zeta = mode[1]
        get = {"wn_interval": mode[0],
               "zeta": None if _is_number_pair(zeta) else zeta,
               "zeta_interval": zeta if _is_number_pair(zeta) else None}.get
    else:
        raise TypeError(
            f"{name} must be a mode estimate (an object with wn_interval and "
            "zeta or zeta_interval), a dict with those keys or a pair "
            f"(wn_interval, zeta), got {type(mode).__name__}")
    if get("wn_interval") is None:
        raise ValueError(f"{name} has no wn_interval")
    if get("zeta") is None and get("zeta_interval") is None:
        raise ValueError(f"{name} needs zeta or zeta_interval")
    return (get("wn"), get("wn_interval"), get("zeta"), get("zeta_interval"),
            get("residue"))


def _widen(estimate, low, high, widen):
    # Written so that widen = 1 returns the interval bit for bit.
    return (low - (widen - 1) * (estimate - low),
            high + (widen - 1) * (high - estimate))


def _one_mode(mode, name, widen):
    """Validate one mode estimate: ``[wn, zeta, band, zeta_band,
    participation]`` with the intervals widened (participation NaN
    without a residue)."""
    wn, band, zeta, zband, residue = _fields(mode, name)
    low, high = _pair(band, f"{name}.wn_interval")
    if not 0 < low < high:
        raise ValueError(f"{name}.wn_interval must satisfy 0 < low < "
                         f"high (rad/s), got ({low}, {high})")
    wn = 0.5 * (low + high) if wn is None else \
        _validate.positive(wn, f"{name}.wn")
    if not low <= wn <= high:
        raise ValueError(f"{name}.wn_interval ({low:g}, {high:g}) must "
                         f"contain the estimate wn={wn:g} rad/s")
    if zband is not None:
        zlo, zhi = _pair(zband, f"{name}.zeta_interval")
        if not 0 <= zlo <= zhi < 1:
            raise ValueError(f"{name}.zeta_interval must satisfy 0 <= "
                             f"low <= high < 1, got ({zlo}, {zhi})")
    zeta = 0.5 * (zlo + zhi) if zeta is None else \
        _validate.damping_ratio(zeta, f"{name}.zeta")
    if zband is None:
        zlo = zhi = zeta
    elif not zlo <= zeta <= zhi:
        raise ValueError(f"{name}.zeta_interval ({zlo:g}, {zhi:g}) must "
                         f"contain the estimate zeta={zeta:g}")
    low, high = _widen(wn, low, high, widen)
    if low <= 0:
        raise ValueError(f"widen={widen:g} takes the lower end of "
                         f"{name}.wn_interval to {low:g} <= 0 rad/s")
    # Damping stays physical: clipped to [0, 0.99] (or the estimate).
    zlo, zhi = _widen(zeta, zlo, zhi, widen)
    zlo, zhi = max(zlo, 0.0), min(zhi, max(0.99, zeta))
    # |2 r / p| = 2 |r| / wn: the size of the mode's static gain
    # ``r / (0 - p) + conj``, whatever the residue's phase.
    part = np.nan
    if residue is not None:
        try:
            part = 2 * abs(complex(residue)) / wn
        except (TypeError, ValueError):
            raise TypeError(f"{name}.residue must be a number, got "
                            f"{type(residue).__name__}") from None
    return [wn, zeta, (low, high), (zlo, zhi), part]


def _as_modes(modes, widen=1.0, participation=None):
    """Validate `modes` and return a tuple of :class:`ModeBand`."""
    widen = _validate.real_scalar(widen, "widen")
    if widen < 1:
        raise ValueError(f"widen must be >= 1, got {widen}")
    if isinstance(modes, (str, bytes, numbers.Number)):
        raise TypeError("modes must be a sequence of mode estimates, got "
                        f"{type(modes).__name__}")
    if _is_single_mode(modes):
        modes = [modes]
    try:
        modes = list(modes)
    except TypeError:
        raise TypeError("modes must be a sequence of mode estimates, got "
                        f"{type(modes).__name__}") from None
    if not modes:
        raise ValueError("modes must hold at least one mode")
    out = [_one_mode(mode, f"modes[{i}]", widen)
           for i, mode in enumerate(modes)]
    parts = np.array([m[4] for m in out])
    if participation is not None:
        parts = _validate.frequency_array(participation, "participation") \
            .reshape(-1)
        if parts.size != len(out):
            raise ct.ControlDimension(f"participation must give {len(out)} "
                                      f"values, got {parts.size}")
    elif not np.all(np.isfinite(parts) & (parts > 0)):
        parts = np.ones(len(out))
    parts = parts / parts.sum()
    modes = [ModeBand(float(m[0]), float(m[1]), tuple(map(float, m[2])),
                      tuple(map(float, m[3])), float(p))
             for m, p in zip(out, parts)]
    return tuple(sorted(modes, key=lambda m: m.wn))


# -- the uncertain modal plant ---------------------------------------------------
def uncertain_plant_from_modes(modes, *, widen=1.0, zeta_uncertain=True,
                               participation=None, vectorized=True):
    r"""The uncertain modal plant whose box is the modes' intervals.

    One uncertain parameter per mode frequency, ``'wn0'``, ``'wn1'``, ...
    (modes sorted by frequency), bounded by the mode's ``wn_interval``
    widened about the estimate; with `zeta_uncertain` (the default) also ``'zeta0'``,
    ... bounded by the widened ``zeta_interval`` (modes whose interval has
    zero width keep their damping fixed).

    Parameters
    ----------
    modes : sequence of mode estimates
        Objects with attributes ``wn_interval`` (undamped natural
        frequencies, rad/s) and ``zeta`` or ``zeta_interval``, and
        optionally ``wn`` (the estimate, rad/s; default the interval's
        midpoint) and ``residue`` (complex residue of the pole in the
        fitted transfer function); or dicts with these keys; or pairs
        ``(wn_interval, zeta)``.  A single mode may be passed alone.
    widen : float, optional
        Widening factor >= 1 for drift in service: each interval's
        half-widths (estimate to either end) are multiplied by `widen`,
        about the estimate.  The frequency interval must stay > 0; the
        damping interval is clipped to [0, 0.99].
    zeta_uncertain : bool, optional
        Make the damping ratios uncertain parameters too (default True:
        an estimate's damping is as uncertain as its frequency); False
        holds them at the estimates.
    participation : array_like, optional
        Static deflection of each mode, in the order of `modes` (> 0,
        relative; normalised to sum to 1).  Default :math:`2 |\mathrm{residue}| /
        \omega_n`
        of each mode, the size of its static gain, or equal
        participations if a residue is missing.
    vectorized : bool, optional
        Build stacks of plants in one call (default True).

    Returns
    -------
    UncertainPlant
        Its plant is a :class:`MechanicalSystem` in modal coordinates:
        unit modal masses :math:`M = I`,
        :math:`K = \mathrm{diag}(\omega_{n,i}^2)`,
        :math:`C = \mathrm{diag}(2 \zeta_i \omega_{n,i})` and input gains
        :math:`D_i = \omega_{n,i}^2 p_i`,
        so that mode ``i``'s static deflection is its participation
        ``p_i`` at every frequency of the box.  The nominal parameters are
        the estimates.  The plant carries the validated modes as
        ``plant.modes`` (a tuple of :class:`ModeBand`).

    Raises
    ------
    ValueError
        For no modes, an interval that does not contain its estimate, a
        NaN, ``widen < 1`` or a widening that reaches 0 rad/s.
    TypeError
        For modes or intervals of the wrong type.

    Notes
    -----
    The residual energy of this plant (:func:`residual_energy`) is
    :math:`F^2 = \sum_i (v_i^2 + \omega_{n,i}^2 e_i^2) / 2` over the modal
    displacement errors ``e_i`` and velocities ``v_i``; undamped, it is
    :math:`\sum_i (\omega_{n,i} p_i V_i)^2 / 2` for residual vibrations ``V_i``, so
    :func:`minimax_design` weighs each mode by :math:`\omega_{n,i} p_i`.

    Examples
    --------
    >>> import control_shapers as cs
    >>> modes = [((1.6, 2.4), 0.02), ((5.6, 8.4), 0.05)]
    >>> plant = cs.uncertain_plant_from_modes(modes, widen=1.5)
    >>> plant
    UncertainPlant(wn0 in [1.4, 2.6], wn1 in [4.9, 9.1])
    >>> plant.plant().ndof
    2
    """
    modes = _as_modes(modes, widen, participation)
    names, bounds, nominal = [], {}, {}
    for i, mode in enumerate(modes):
        bounds[f"wn{i}"] = mode.wn_interval
        nominal[f"wn{i}"] = mode.wn
    uncertain_zeta = [i for i, m in enumerate(modes) if zeta_uncertain
                      and m.zeta_interval[1] > m.zeta_interval[0]]
    for i in uncertain_zeta:
        bounds[f"zeta{i}"] = modes[i].zeta_interval
        nominal[f"zeta{i}"] = modes[i].zeta
    names = list(bounds)
    zetas = np.array([m.zeta for m in modes])
    parts = np.array([m.participation for m in modes])
    m = len(modes)
    diag = np.arange(m)

    def build(**params):
        if set(params) != set(names):
            raise TypeError(f"build needs the parameters {names}")
        single = all(np.ndim(v) == 0 for v in params.values())
        wn = np.stack(np.broadcast_arrays(
            *[np.atleast_1d(np.asarray(params[f"wn{i}"], dtype=float))
              for i in range(m)]), axis=-1)
        zeta = np.broadcast_to(zetas, wn.shape).copy()
        for i in uncertain_zeta:
            zeta[:, i] = params[f"zeta{i}"]
        K = np.zeros(wn.shape + (m,))
        C = np.zeros(wn.shape + (m,))
        K[:, diag, diag] = wn ** 2
        C[:, diag, diag] = 2 * zeta * wn
        D = wn ** 2 * parts
        if single:
            K, C, D = K[0], C[0], D[0]
        return MechanicalSystem(np.eye(m), C, K, D, name="modal plant")

    plant = UncertainPlant(build, bounds, nominal, vectorized=vectorized)
    plant.modes = modes
    return plant
