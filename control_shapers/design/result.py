"""The one result type of every designer."""

import numpy as np
from scipy.optimize import OptimizeResult

from ..residual._equal import same

__all__ = ["DesignResult"]


class DesignResult(OptimizeResult):
    """Result of a designer (a ``scipy.optimize.OptimizeResult``).

    :func:`~control_shapers.minimax_design`,
    :func:`~control_shapers.bangbang_design`,
    :func:`~control_shapers.tolerance_design`,
    :func:`~control_shapers.shortest_filter` and
    :func:`~control_shapers.si_from_modes` return one.  The fields below
    are always present; each designer adds its own (listed in its
    Returns section).  Fields are read as attributes or as keys.

    Attributes
    ----------
    shaper : Shaper or None
        The designed time-delay filter (None for a bang-bang design).
    profile : BangBang or None
        The designed bang-bang profile (None for a shaper design).
    success : bool
        True only if the design converged and its worst case is certified
        over the whole box (or all the given points): the optimizer
        converged and, for a tolerance design, ``max_cost <= vtol (1 +
        1e-6)``.
    status : int
        0 when `success`, else 1.
    message : str
        What was done, or what limited the design.
    nit, nfev : int or None
        Optimizer iterations and cost evaluations, summed over the
        solves (None where the designer does not count them:
        :func:`~control_shapers.si_from_modes`).
    max_cost : float
        The worst cost over the whole box, certified by a fine check:
        the (weighted) residual energy ``F`` for
        :func:`~control_shapers.minimax_design` and
        :func:`~control_shapers.bangbang_design`; the largest residual
        vibration ratio ``V`` over the selected modes for the tolerance
        designs (:func:`~control_shapers.tolerance_design`,
        :func:`~control_shapers.shortest_filter`,
        :func:`~control_shapers.si_from_modes`).
    worst_params : dict
        Values of the uncertain parameters where `max_cost` is reached
        (empty without an uncertain box: a fixed plant or given mode
        points).
    worst_vibration : ndarray (nmodes,)
        Worst residual vibration ratio ``V`` of each selected mode (in
        order of increasing undamped natural frequency) over the box or
        the points.  Empty for a bang-bang profile, whose steps sum to
        zero (no vibration ratio).
    worst_modes : ndarray (nmodes, 2)
        The mode point (undamped natural frequency in rad/s, damping
        ratio) where each `worst_vibration` is reached.
    worst_vibration_params : list of dict
        For each selected mode, the values of the uncertain parameters
        where its `worst_vibration` is reached (empty dicts without an
        uncertain box).  Set by :func:`~control_shapers.minimax_design`.
    limiting_mode : int or None
        Index (into `worst_vibration`) of the mode with the largest worst
        residual vibration, None without modes.  Set by
        :func:`~control_shapers.minimax_design`.
    bounds : dict
        What was in force: for example ``max_duration`` (s, or None),
        ``positive``, ``num_impulses`` and, for tolerance designs,
        ``vtol`` and ``max_impulses``.

    Examples
    --------
    >>> import control as ct
    >>> import control_shapers as cs
    >>> result = cs.tolerance_design(ct.tf([4], [1, 0.4, 4]), vtol=0.05)
    >>> isinstance(result, cs.DesignResult), result.success
    (True, True)
    >>> result.shaper.name, result.bounds['vtol']
    ('SI', 0.05)
    """

    def __repr__(self):
        design = self.get("shaper")
        if design is None:
            design = self.get("profile")
        if design is None:
            design = self.get("smoother")
        lines = [f"DesignResult({design!r})",
                 f"  success: {self.get('success')}",
                 f"  message: {self.get('message')}",
                 f"  max_cost: {self.get('max_cost'):.6g}"
                 if self.get("max_cost") is not None else "  max_cost: None"]
        vib = self.get("worst_vibration")
        if vib is not None and np.size(vib):
            lines.append("  worst_vibration: "
                         + np.array2string(np.asarray(vib), precision=4))
        if self.get("worst_params"):
            lines.append(f"  worst_params: {self.get('worst_params')}")
        lines.append(f"  bounds: {self.get('bounds')}")
        return "\n".join(lines)

    def __str__(self):
        return self.__repr__()

    def __eq__(self, other):
        # Field by field: a dict's == would ask an array for its truth.
        if not isinstance(other, DesignResult):
            return NotImplemented
        return same(dict(self), dict(other))

    def __ne__(self, other):
        # dict's own != would bypass __eq__.
        equal = self.__eq__(other)
        return equal if equal is NotImplemented else not equal

    __hash__ = None


def _status(success):
    """The `status` code of a design: 0 for success, else 1."""
    return 0 if success else 1


def _no_modes():
    """`worst_vibration` and `worst_modes` of a design without modes."""
    return np.zeros(0), np.zeros((0, 2))


def _by_mode(v, wn, zeta, params, names):
    """The per-mode worst-vibration fields of a design over samples.

    Parameters
    ----------
    v, wn, zeta : ndarray (N, m) or None
        Residual vibration ratio, undamped natural frequency and damping
        of every selected mode at every sample (None: no modes).
    params : ndarray (N, nparams)
        The samples' parameter values.
    names : sequence of str
        The parameter names.

    Returns
    -------
    dict
        ``worst_vibration`` (m,), ``worst_modes`` (m, 2),
        ``worst_vibration_params`` (list of m dicts) and
        ``limiting_mode`` (int or None).
    """
    if v is None or v.size == 0:
        return _worst_by_mode(*_no_modes(), [], names)
    k = np.argmax(v, axis=0)
    m = np.arange(v.shape[1])
    return _worst_by_mode(v[k, m], np.column_stack([wn[k, m], zeta[k, m]]),
                          [params[i] for i in k], names)


def _worst_by_mode(worst, at, params, names):
    """The per-mode worst-vibration fields from each mode's worst point.

    Parameters
    ----------
    worst : array_like (m,)
        The worst residual vibration ratio of every selected mode.
    at : array_like (m, 2)
        The (wn, zeta) where each is reached.
    params : sequence of m array_like (nparams,)
        The parameter point where each is reached (empty rows for a
        design without parameters).
    names : sequence of str
        The parameter names (empty for a design without parameters).

    Returns
    -------
    dict
        The fields of :func:`_by_mode`; ``limiting_mode`` is the position
        of the mode with the largest worst V (None without modes).
    """
    worst = np.asarray(worst, dtype=float).reshape(-1)
    at = np.asarray(at, dtype=float).reshape(-1, 2)
    points = [dict(zip(names, np.asarray(p, dtype=float).reshape(-1)
                       .tolist())) for p in params]
    limiting = int(np.argmax(worst)) if worst.size else None
    return dict(worst_vibration=worst, worst_modes=at,
                worst_vibration_params=points, limiting_mode=limiting)
