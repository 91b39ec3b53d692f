"""The shortest positive smoother within a residual-vibration tolerance.

For a fixed length ``T`` the kernel ``w(t) = sum_i a_i B_i(t / T)`` (the
clamped uniform B-spline basis of :meth:`Smoother.from_bspline
<control_shapers.Smoother.from_bspline>`) has a residual-vibration phasor
linear in the coefficients ``a``: ``V(wn, zeta) = |sum_i a_i P_i(wn, zeta,
T)|``, each ``P_i`` a closed-form integral.  ``a >= 0`` makes the kernel
positive; ``V <= vtol`` at a point is kept by an inscribed polygon
(``Re(P e^{-j theta_m}) <= vtol cos(pi / M)`` for ``M`` directions), so the
existence of a smoother of length ``T`` is a linear program (HiGHS).  A
bisection on ``T`` finds the shortest; the result is certified with the
exact ``V`` on a fine grid of the band (or of the uncertain box), and the
points it violates are added (cutting planes) until it holds.
"""

import control as ct
import numpy as np
from scipy.interpolate import BSpline
from scipy.optimize import linprog

from .. import _validate, config
from .._threads import single_blas_thread
from ..families._shortest_lp import _RTOL, _half_planes
from ..plants._box import _check_num
from ..plants.mechanical import MechanicalSystem
from ..plants.uncertain import UncertainPlant
from ..shapers.smoother import (
    Smoother,
    _bspline_pieces,
    _moments,
    _reflect_matrix,
)
from .result import DesignResult, _status, _worst_by_mode
from .tolerance import _default_modes, mode_samples

__all__ = ["smoother_design"]

# Directions of the polygon that keeps |P| <= vtol (inscribed: exact
# inside the circle; cos(pi / 24) = 0.9914 of vtol at worst).
_DIRECTIONS = 24
# Relative resolution of the bisection on the length.
_T_RTOL = 1e-3
# Cutting-plane rounds and points added per round.
_ROUNDS = 12
_ADD_MAX = 40
# Design points across a band, and fine-check points.
_BAND_POINTS = 24
# Widest band (w_high / w_low) the fine grid resolves.
_MAX_BAND_RATIO = 1e4
# Design points per mode of a plant.
_MODE_POINTS = 48
_FINE_POINTS = 2001


class _Basis:
    """The B-spline basis of the kernel and its per-coefficient phasors."""

    def __init__(self, pieces, degree):
        self.pieces, self.degree = pieces, degree
        _, local = _bspline_pieces(pieces, degree)      # (nb, np, d+1)
        self.size = local.shape[0]
        self.reflected = local @ _reflect_matrix(degree).T
        # Area of each basis function on [0, 1].
        self.area = (local / np.arange(1, degree + 2)).sum(axis=(1, 2)) \
            / pieces
        knots = np.concatenate([np.zeros(degree), np.linspace(0, 1, pieces
                                                              + 1),
                                np.ones(degree)])
        self.knots = knots

    def phasors(self, wn, zeta, T):
        """``P`` (npts, nbasis): V = |P a| for the kernel sum a_i B_i(t/T)."""
        rate = wn * (zeta + 1j * np.sqrt(1 - zeta ** 2))
        h = T / self.pieces
        moments = _moments(-rate * h, self.degree)       # (npts, d+1)
        right = np.arange(1, self.pieces + 1) * h
        decay = np.exp(rate[:, None] * (right - T))      # (npts, np)
        return h * np.einsum("pk,pj,ikj->pi", decay, moments, self.reflected)

    def second_derivative(self):
        """Matrix of the B-spline coefficients of ``w''`` (times T**2)."""
        rows = []
        for i in range(self.size):
            unit = np.zeros(self.size)
            unit[i] = 1.0
            rows.append(BSpline(self.knots, unit, self.degree)
                        .derivative(2).c[:self.size - 2])
        return np.array(rows).T


def _feasible(basis, points, T, vtol, zero_ends, max_jerk, jerk_matrix):
    """The LP at length `T`: coefficients, or None if infeasible."""
    # Variables a T (a kernel of unit area has a ~ 1/T): the LP is the
    # same at every time scale.
    P = basis.phasors(points[0], points[1], T) / T
    theta = 2 * np.pi * np.arange(_DIRECTIONS) / _DIRECTIONS
    # Every direction at every point (point-major rows).
    A_ub = _half_planes(P[:, None, :], theta).reshape(-1, basis.size)
    b_ub = np.full(A_ub.shape[0], vtol * np.cos(np.pi / _DIRECTIONS))
    if max_jerk is not None:
        D = jerk_matrix / T ** 3
        A_ub = np.vstack([A_ub, D, -D])
        b_ub = np.concatenate([b_ub, np.full(2 * D.shape[0], max_jerk)])
    bounds = [(0, None)] * basis.size
    if zero_ends:
        bounds[0] = bounds[-1] = (0, 0)
    res = linprog(np.zeros(basis.size), A_ub=A_ub, b_ub=b_ub,
                  A_eq=basis.area[None, :], b_eq=[1.0],
                  bounds=bounds, method="highs")
    return res.x if res.status == 0 else None


def _bisect(basis, points, T_lo, T_hi, solve, counts):
    """Shortest feasible length in [T_lo, T_hi] (T_hi grown if needed)."""
    coef = solve(points, T_hi)
    counts["nit"] += 1
    grown = 0
    while coef is None:
        if grown >= 8:
            return None, T_hi
        T_lo, T_hi = T_hi, 2 * T_hi
        coef = solve(points, T_hi)
        counts["nit"] += 1
        grown += 1
    while T_hi - T_lo > _T_RTOL * T_hi:
        mid = 0.5 * (T_lo + T_hi)
        trial = solve(points, mid)
        counts["nit"] += 1
        if trial is None:
            T_lo = mid
        else:
            T_hi, coef = mid, trial
    return coef, T_hi


def _band_mesh(band, zeta, num, num_zeta):
    """`num` frequencies (geometric) by `num_zeta` damping ratios (one for
    a single damping) of the band, as flat arrays."""
    w = np.geomspace(band[0], band[1], num)
    z = np.unique(np.linspace(zeta[0], zeta[1], num_zeta))
    W, Z = np.meshgrid(w, z)
    return W.ravel(), Z.ravel()


def _targets(target, zeta, modes, num):
    """Design points, fine-check points (per mode), what they cover, and
    the specification for ``bounds``."""
    if not isinstance(target, (UncertainPlant, MechanicalSystem,
                               ct.InputOutputSystem)):
        band = _validate.interval(target, "band", positive=True,
                                  closed=True)
        if band[1] > _MAX_BAND_RATIO * band[0]:
            raise ValueError(
                f"band must span at most a factor {_MAX_BAND_RATIO:g} "
                f"(w_high <= {_MAX_BAND_RATIO:g} w_low), got {band}: above "
                "its band a smoother's V keeps falling, so cap the upper "
                "edge")
        zeta = _zeta_range(zeta)
        return (_band_mesh(band, zeta, _BAND_POINTS, 3),
                [_band_mesh(band, zeta, _FINE_POINTS, 5)], "on a fine grid of the band",
                dict(band=band, zeta=zeta), None)
    if zeta is not None:
        raise ValueError("zeta is given by the plant's modes: pass it only "
                         "with a band")
    picked = _default_modes(target, modes)
    if isinstance(target, UncertainPlant):
        design = target.grid(num)
        fine = target.grid(_check_num(target, config._get("check_grid")))
        wn, z = mode_samples(target, design, picked)
        wf, zf = mode_samples(target, fine, picked)
        where = "on the fine grid of the box"
        located = (target.names, fine)
    else:
        wn, z = mode_samples(target, None, picked)
        wf, zf = wn, z
        where = "of the plant"
        located = None
    checks = [(wf[:, j], zf[:, j]) for j in range(wf.shape[1])]
    return (_subsample(wn, z), checks, where, dict(modes=picked), located)


def _subsample(wn, zeta):
    """At most ``_MODE_POINTS`` design points per mode, evenly spread in
    the order of frequency (the fine check adds what they miss)."""
    w_out, z_out = [], []
    for j in range(wn.shape[1]):
        order = np.argsort(wn[:, j], kind="stable")
        pick = order[np.unique(np.linspace(0, order.size - 1, min(
            order.size, _MODE_POINTS)).round().astype(int))]
        w_out.append(wn[pick, j])
        z_out.append(zeta[pick, j])
    return np.concatenate(w_out), np.concatenate(z_out)


def _zeta_range(zeta):
    if zeta is None:
        zeta = 0.0
    if np.ndim(zeta) == 0:
        z = _validate.damping_ratio(zeta)
        return (z, z)
    lo, hi = _validate.interval(zeta, "zeta", closed=True)
    _validate.damping_ratio(lo)
    _validate.damping_ratio(hi)
    return (lo, hi)


@single_blas_thread
def smoother_design(target, *, vtol=None, zeta=None, modes=None,
                    degree=4, pieces=8, zero_ends=True, max_jerk=None,
                    grid=None, name=None):
    r"""Shortest positive smoother with ``V <= vtol`` over a band or a
    plant's modes.

    The kernel is a clamped uniform B-spline of `degree` on `pieces`
    equal pieces of ``[0, T]`` with coefficients ``>= 0`` (so ``w >= 0``)
    and unit area.  For a fixed ``T`` the residual vibration is linear in
    the coefficients, so whether a smoother of length ``T`` exists is a
    linear program (``scipy.optimize.linprog``, HiGHS;
    :math:`|P| \le v_\mathrm{tol}` by
    an inscribed 24-gon); a bisection on ``T`` (to 1e-3 relative) finds
    the shortest.  The result is certified with the exact
    :meth:`Smoother.residual_vibration
    <control_shapers.Smoother.residual_vibration>` on a fine grid (2001
    frequencies x 5 damping ratios of a band, or every mode of the fine
    grid of an uncertain box, ``shapers.check_grid``); violated points are
    added and the problem solved again (at most 12 rounds).

    Parameters
    ----------
    target : tuple or plant
        ``(w_low, w_high)``: a band of undamped natural frequencies in
        rad/s (``0 < w_low <= w_high``); or an UncertainPlant,
        MechanicalSystem, StateSpace or TransferFunction whose ringing
        modes (:func:`~control_shapers.mode_samples`, the rule of
        :func:`~control_shapers.ringing_modes`) must meet the tolerance
        (estimated modes with intervals: build the plant with
        :func:`~control_shapers.uncertain_plant_from_modes`).
    vtol : float, optional
        Tolerable residual vibration ratio in [0.001, 1); default
        ``shapers.vtol`` (0.05).
    zeta : float or (float, float), optional
        Damping ratio, or an interval of them, in [0, 1), for a band
        only (default 0).
    modes : int or sequence of int, optional
        Mode indices of a plant (default its ringing modes).
    degree : int, optional
        Polynomial degree of the pieces, 1 to 8 (default 4).
    pieces : int, optional
        Number of equal pieces, 1 to 64 (default 8).
    zero_ends : bool, optional
        Make :math:`w(0) = w(T) = 0` (default True): the smoothed command
        starts and ends with zero slope.
    max_jerk : float, optional
        Bound on :math:`|w''|` in 1/s**3: the jerk of the command smoothed
        from a unit step (kept through the B-spline coefficients of
        :math:`w''`, which bound it); needs ``degree >= 2``.
    grid : int, optional
        Parameter points per axis of an uncertain plant's design grid
        (default ``shapers.grid``).
    name : str, optional
        Name of the smoother (default ``'smoother'``).

    Returns
    -------
    DesignResult
        The common fields (``shaper`` and ``profile`` None), with
        ``smoother`` the :class:`~control_shapers.Smoother`,
        ``max_cost`` its certified worst V, ``worst_params`` the
        parameters of the box where it is reached (empty for a band or a
        fixed plant), ``worst_vibration``, ``worst_modes`` and
        ``worst_vibration_params`` per mode (one entry for a band; the
        parameter dicts empty for a band or a fixed plant),
        ``limiting_mode`` the position of the mode with the largest worst
        V, ``bounds``
        (``vtol``, ``degree``, ``pieces``, ``zero_ends``, ``max_jerk``,
        and ``band`` and ``zeta``, or ``modes``) and ``refinements`` (the
        cutting-plane rounds).  ``success`` is True only if ``max_cost
        <= vtol (1 + 1e-6)`` on the fine check; otherwise the message
        says what limited the design.

    Raises
    ------
    ValueError
        For a bad band, damping, tolerance, degree, number of pieces or
        jerk bound, or a plant without a ringing mode.
    TypeError
        For a wrong type of argument.

    Examples
    --------
    >>> import numpy as np
    >>> import control_shapers as cs
    >>> w = 2 * np.pi * 40.0
    >>> result = cs.smoother_design((0.8 * w, 1.25 * w), zeta=0.05)
    >>> result.success, round(result.smoother.duration * 40.0, 2)
    (True, 1.16)
    """
    vtol = _validate.tolerance(config._get("vtol", vtol), design=True)
    degree = _validate.count(degree, "degree", minimum=1)
    pieces = _validate.count(pieces, "pieces", minimum=1)
    if degree > 8:
        raise ValueError(f"degree must be <= 8, got {degree}")
    if pieces > 64:
        raise ValueError(f"pieces must be <= 64, got {pieces}")
    zero_ends = _validate.boolean(zero_ends, "zero_ends")
    if zero_ends and pieces + degree < 3:
        raise ValueError("zero_ends needs pieces + degree >= 3")
    if max_jerk is not None:
        max_jerk = _validate.positive(max_jerk, "max_jerk")
        if degree < 2:
            raise ValueError("max_jerk needs degree >= 2")
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    num = config._get("grid", grid)
    points, checks, where, spec, located = _targets(target, zeta, modes, num)
    basis = _Basis(pieces, degree)
    jerk = basis.second_derivative() if max_jerk is not None else None

    def solve(pts, T):
        return _feasible(basis, pts, T, vtol, zero_ends, max_jerk, jerk)

    counts = {"nit": 0}
    w_all = np.concatenate([w for w, _ in checks])
    T_hi = 2 * np.pi / w_all.min()
    T_lo = 0.0
    limit = vtol * (1 + _RTOL)
    rounds = 0
    best = None
    for rounds in range(_ROUNDS):  # noqa: B007
        coef, T = _bisect(basis, points, T_lo, T_hi, solve, counts)
        if coef is None:
            break
        best = Smoother.from_bspline(np.maximum(coef, 0.0), T,
                                     degree=degree, name=name or "smoother")
        per, at, add, _ = _worst_points(best, checks, limit)
        if per.max() <= limit:
            break
        points = (np.concatenate([points[0], add[0]]),
                  np.concatenate([points[1], add[1]]))
        T_lo, T_hi = 0.0, T * 1.5
    return _design_result(best, checks, located, limit, vtol, where, spec,
                          counts, rounds, dict(degree=degree, pieces=pieces,
                                               zero_ends=zero_ends,
                                               max_jerk=max_jerk))


def _worst_points(smoother, checks, limit):
    per, at, add_w, add_z, index = [], [], [], [], []
    for w, z in checks:
        v = smoother.residual_vibration(w, z)
        k = int(np.argmax(v))
        per.append(float(v[k]))
        index.append(k)
        at.append((float(w[k]), float(z[k])))
        bad = np.flatnonzero(v > limit * 0.999)
        bad = bad[np.argsort(v[bad])[::-1][:_ADD_MAX]]
        add_w.append(w[bad])
        add_z.append(z[bad])
    return (np.array(per), np.array(at),
            (np.concatenate(add_w), np.concatenate(add_z)), index)


def _design_result(best, checks, located, limit, vtol, where, spec, counts,
                   rounds, options):
    """The DesignResult: the smoother certified on the check points, or
    why there is none."""
    bounds = dict(vtol=vtol, **options, **spec)
    worst_params, points = {}, [()] * len(checks)
    if best is None:
        per, at = np.full(len(checks), np.inf), np.full((len(checks), 2),
                                                       np.nan)
        message = (f"no positive smoother with V <= vtol={vtol:g} {where} "
                   "up to 256 periods of the lowest frequency: the "
                   "constraints (zero_ends, max_jerk) or the basis "
                   "(degree, pieces) are too tight")
        success = False
    else:
        per, at, _, index = _worst_points(best, checks, limit)
        if located is not None:
            names, fine = located
            worst = fine[index[int(np.argmax(per))]]
            worst_params = dict(zip(names, worst.astype(float).tolist()))
            points = [fine[i] for i in index]
        success = bool(per.max() <= limit)
        if success:
            message = (f"V <= vtol={vtol:g} {where} (length "
                       f"{best.duration:.6g} s, {counts['nit']} LPs)")
        else:
            message = (f"V = {per.max():.4g} > vtol={vtol:g} {where} after "
                       f"{rounds + 1} cutting-plane rounds: the design "
                       "grid misses the worst points")
    return DesignResult(
        smoother=best, shaper=None, profile=None, success=success,
        status=_status(success), message=message, nit=counts["nit"],
        nfev=None, max_cost=float(per.max()), worst_params=worst_params,
        **_worst_by_mode(per, at, points, located[0] if located and
                         best is not None else ()), bounds=bounds,
        refinements=int(rounds))
