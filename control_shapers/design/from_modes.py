"""The shortest specified-insensitivity shaper over estimated modes.

Estimated modes (objects with ``wn_interval`` and ``zeta`` or
``zeta_interval``, such as the estimates of a modal fit; dicts with these
keys; or pairs ``(wn_interval, zeta)``; see
:func:`~control_shapers.uncertain_plant_from_modes` for the uncertain
modal plant of the same intervals) give the shortest shaper holding
``V <= vtol`` over the intervals of every mode (:func:`si_from_modes`).
Frequencies are undamped natural frequencies in rad/s throughout.
"""


import numpy as np

from .. import _validate, config
from .._threads import single_blas_thread
from ..families import SI
from ..families._shortest_lp import _RTOL, shortest
from ..families.insensitive import _si_check
from ..plants.from_modes import _as_modes
from ..shapers._vibration import _vibration_phasor
from ..shapers.shaper import Shaper
from .result import DesignResult, _status, _worst_by_mode

__all__ = ["si_from_modes"]

# Dense check of a multi-mode SI design (points per band, damping values
# of a damping range).
_CHECK_NUM, _CHECK_ZETA = 20001, 21
# Points of the direct design (per band, damping values of a range).
_DESIGN_NUM, _DESIGN_ZETA = 121, 5


# -- specified insensitivity over several modes ----------------------------------
def _band_points(modes, num, znum):
    """(w, zeta) of a grid of every band: `num` frequencies times `znum`
    damping values of the mode's damping interval (1 if fixed)."""
    ws, zs, index = [], [], []
    for i, mode in enumerate(modes):
        zlo, zhi = mode.zeta_interval
        zgrid = np.array([mode.zeta]) if zhi <= zlo else \
            np.unique(np.concatenate([np.linspace(zlo, zhi, znum),
                                      [mode.zeta]]))
        w, z = np.meshgrid(np.linspace(*mode.wn_interval, num), zgrid)
        ws.append(w.ravel())
        zs.append(z.ravel())
        index.append(np.full(w.size, i))
    return np.concatenate(ws), np.concatenate(zs), np.concatenate(index)


def _worst_vibration(shaper, w, zeta):
    """Largest V of `shaper` over points and where (index)."""
    value = np.abs(_vibration_phasor(np.asarray(shaper.amplitudes),
                                     np.asarray(shaper.times), w, zeta)[0])
    k = int(np.argmax(value))
    return float(value[k]), k


def _zeta_grid(mode, znum):
    """Damping values of a mode's interval (its estimate if fixed)."""
    zlo, zhi = mode.zeta_interval
    if zhi <= zlo:
        return np.array([mode.zeta])
    return np.unique(np.concatenate([np.linspace(zlo, zhi, znum),
                                     [mode.zeta]]))


def _direct_si(cascade, modes, vtol):
    """The shortest filter over every band at once (the LP solver on 121
    frequencies of every band, certified by SI's check of each band), or
    None unless it is shorter than the cascade and holds the
    tolerance."""
    w, z, _ = _band_points(modes, _DESIGN_NUM, _DESIGN_ZETA)
    zetas = [_zeta_grid(mode, _CHECK_ZETA) for mode in modes]

    def check(amps, times):
        worst, w_new, z_new = 0.0, [], []
        for mode, zs in zip(modes, zetas):
            v, points = _si_check(amps, times, mode.wn_interval, zs, vtol)
            worst = max(worst, v)
            bad = sorted([(p[2], p[0], p[1]) for p in points
                          if p[2] > vtol * (1 - 1e-7)], reverse=True)[:8]
            w_new += [b[1] for b in bad]
            z_new += [b[2] for b in bad]
        return worst, (np.array(w_new), np.array(z_new))

    out = shortest(w, z, vtol, check)
    if out["violation"] > 0 or \
            out["times"][-1] >= cascade.duration * (1 - 1e-6):
        return None
    return out["amps"], out["times"]


@single_blas_thread
def si_from_modes(modes, *, vtol=None, widen=1.0, zeta_uncertain=True,
                  shorten=True, name=None):
    """Shortest shaper holding ``V <= vtol`` over the intervals of all modes.

    For one mode, ``SI(wn_interval, zeta, vtol=vtol)``.  For several, the
    cascade of the per-mode :class:`SI` shapers: on the band of mode ``j``
    its residual vibration is ``V_j`` times the others' ``V_i <= 1`` (a
    positive shaper whose amplitudes sum to 1), so at most `vtol`.  A
    direct search over all bands at once then tries to shorten it.

    Parameters
    ----------
    modes : sequence of mode estimates
        As for :func:`uncertain_plant_from_modes` (``wn_interval`` of
        undamped natural frequencies in rad/s, ``zeta`` or
        ``zeta_interval``).
    vtol : float, optional
        Tolerable residual vibration ratio in [0.001, 1); default
        ``shapers.vtol`` (0.05).
    widen : float, optional
        Widening factor >= 1 of the intervals' half-widths.
    zeta_uncertain : bool, optional
        Hold the tolerance over each mode's damping interval too (default
        True: an estimate's damping is as uncertain as its frequency);
        False holds it at the estimated damping only.  A mode given with
        one damping value has no interval and is held at that value.
    shorten : bool, optional
        Try the direct multi-mode search (default True).
    name : str, optional
        Default ``'SI'``.

    Returns
    -------
    DesignResult
        The common fields, with ``shaper`` the shaper, ``max_cost`` the
        largest V over every band, ``worst_vibration`` the largest V
        over each band (dense check: 20001 frequencies of every band,
        times 21 damping values of a damping interval, at each mode's
        damping otherwise), ``worst_modes`` the (wn, zeta) where it is
        reached, ``limiting_mode`` the position of the band with the
        largest, ``worst_params`` empty (and ``worst_vibration_params`` a
        list of empty dicts), ``nit`` and ``nfev`` None,
        and ``bounds`` with ``vtol``, ``positive`` (True), ``widen`` and
        ``zeta_uncertain``; ``success`` is True if ``max_cost <= vtol (1
        + 1e-6)``.  Also ``modes`` (the :class:`~control_shapers.ModeBand` of each mode,
        with the widened bands the design holds over), ``cascade`` (the
        cascade of the per-mode :class:`~control_shapers.SI` shapers) and ``method``
        (``'single'``, ``'cascade'`` or ``'direct'``: which design was
        kept; the direct one only if shorter than the cascade and within
        the tolerance on the dense check).

    Notes
    -----
    The direct search is the LP solver of
    :func:`~control_shapers.shortest_filter` on 121 frequencies of every
    band (times 5 damping values of a damping interval), certified as
    :class:`~control_shapers.SI` certifies one band (a grid sized to the
    filter's duration, its local maxima polished; the points that fail
    are added), and kept only if shorter than the cascade and within the
    tolerance on the dense check below.

    Examples
    --------
    >>> import control_shapers as cs
    >>> modes = [((1.6, 2.4), 0.02), ((5.6, 8.4), 0.05)]
    >>> result = cs.si_from_modes(modes, vtol=0.05)
    >>> result.success, result.method
    (True, 'direct')
    >>> bool(result.shaper.duration < result.cascade.duration)
    True
    """
    modes = _as_modes(modes, widen)
    vtol = _validate.tolerance(config._get("vtol", vtol), design=True)
    name = "SI" if name is None else name
    parts = []
    for mode in modes:
        zeta = mode.zeta_interval if zeta_uncertain and \
            mode.zeta_interval[1] > mode.zeta_interval[0] else mode.zeta
        parts.append(SI(mode.wn_interval, zeta, vtol=vtol))
    cascade = parts[0]
    for part in parts[1:]:
        cascade = cascade * part
    cascade = cascade.with_name(name)
    if not zeta_uncertain:
        modes = tuple(m._replace(zeta_interval=(m.zeta, m.zeta))
                      for m in modes)
    amps, times, method = cascade.amplitudes, cascade.times, "cascade"
    if len(modes) == 1:
        method = "single"
    elif shorten:
        direct = _direct_si(cascade, modes, vtol)
        if direct is not None:
            (amps, times), method = direct, "direct"
    shaper = Shaper(amps, times, name=name)
    worst, at = [], []
    for mode in modes:
        w, z = _band_points([mode], _CHECK_NUM, _CHECK_ZETA)[:2]
        value, k = _worst_vibration(shaper, w, z)
        worst.append(value)
        at.append((w[k], z[k]))
    worst = np.array(worst)
    success = bool(worst.max() <= vtol * (1 + _RTOL))
    message = (f"V <= vtol={vtol:g} over every band ({method} design, "
               f"{len(shaper)} impulses)" if success else
               f"no shaper found with V <= vtol={vtol:g} over every band "
               f"(max V = {worst.max():.4g}, {method} design)")
    return DesignResult(
        shaper=shaper, profile=None, success=success,
        status=_status(success), message=message, nit=None, nfev=None,
        max_cost=float(worst.max()), worst_params={},
        **_worst_by_mode(worst, at, [()] * len(modes), ()),
        bounds=dict(vtol=vtol, positive=True, widen=float(widen),
                    zeta_uncertain=bool(zeta_uncertain)),
        modes=modes, cascade=cascade, method=method)
