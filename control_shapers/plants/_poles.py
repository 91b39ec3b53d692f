r"""Underdamped modes from poles: one rule for every module.

Which poles are modes, used by every user of the modes (which of them
ring is then :func:`~control_shapers.ringing_modes`'s rule, in
:mod:`~control_shapers.plants.modes`):

* **Which poles.** Continuous-time poles ``s`` (rad/s).  A discrete-time
  system's poles ``z`` map to ``s = log(z) / dt``, as ``ct.damp`` maps
  them; a real ``z`` (negative ones included: they have no conjugate
  partner) maps to a real ``s``.  A pole is oscillatory if
  :math:`\operatorname{Im} s > 10^{-9} \max(1, |s|)`: one pole of each conjugate pair,
  and real
  poles are excluded even with a rounding-size imaginary part.
* **Modes.** Each oscillatory pole is a mode with undamped natural
  frequency :math:`\omega_n = |s|` (rad/s) and damping ratio
  :math:`\zeta = -\operatorname{Re} s / |s|`.  A real part up to :math:`10^{-12}
  \max(1, |s|)` above
  zero is rounding of a marginally stable pole (``zeta = 0``); a larger
  one is an unstable mode (``zeta < 0``).
* **Order.** By increasing ``wn``, ties by increasing ``zeta``.
* **Near-duplicates.** A pole within :math:`10^{-5} |s|` (complex distance) of
  one already kept is the same mode and is dropped: repeated pairs
  (symmetric structures) come out of the eigenvalue solver split by about
  ``eps**(1/multiplicity)``.  The first pole of such a cluster in the
  order above is kept, unchanged.
"""

import control as ct
import numpy as np

# A private module: these helpers are internal, not the package's API.
__all__ = []

# Pole pairs closer than this (relative) are one mode: repeated modes
# (symmetric structures) and rounding in eigenvalues.
SAME_MODE_RTOL = 1e-5
# An imaginary part below this (relative to max(1, |s|)) is rounding of a
# real pole.
REAL_POLE_RTOL = 1e-9
# A positive real part below this (relative to max(1, |s|)) is rounding of
# a marginally stable pole.
STABLE_RTOL = 1e-12


def _scale(poles):
    return np.maximum(1.0, np.abs(poles))


def continuous_poles(sys):
    r"""All poles of `sys` in the continuous-time plane, rad/s.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        The system (already checked by the caller).

    Returns
    -------
    ndarray of complex
        ``ct.poles(sys)``; for a discrete-time system ``log(z) / dt``,
        with real ``z`` (negative ones too) mapped to the real
        :math:`\log(|z|) / \,\mathrm{d}t`, so that they are not taken for modes.
    """
    poles = np.asarray(ct.poles(sys), dtype=complex)
    if not sys.isdtime(strict=True):
        return poles
    real = np.abs(poles.imag) <= REAL_POLE_RTOL * _scale(poles)
    splane = np.empty_like(poles)
    with np.errstate(divide="ignore"):     # z = 0 (a delay): s = -inf
        splane[real] = np.log(np.abs(poles[real])) / sys.dt
    splane[~real] = np.log(poles[~real]) / sys.dt
    return splane


def _oscillatory_index(poles):
    """Indices into the 1-D `poles` of :func:`oscillatory_poles`, in order."""
    index = np.flatnonzero(poles.imag > REAL_POLE_RTOL * _scale(poles))
    wn = np.abs(poles[index])
    index = index[np.lexsort((-poles[index].real / wn, wn))]
    kept = []
    for i in index:
        p = poles[i]
        if not any(abs(p - poles[j]) <= SAME_MODE_RTOL * abs(p) for j in kept):
            kept.append(i)
    return np.array(kept, dtype=int)


def oscillatory_poles(poles):
    r"""Distinct oscillatory poles, one per underdamped mode.

    Parameters
    ----------
    poles : array_like of complex
        Continuous-time poles, rad/s (any shape; conjugates optional).

    Returns
    -------
    ndarray of complex
        The poles with :math:`\operatorname{Im} s > 10^{-9} \max(1, |s|)`,
        near-duplicates
        (within :math:`10^{-5} |s|`) dropped, sorted by undamped natural
        frequency :math:`|s|` and then damping ratio (see the module notes).
        Unstable poles are kept; the caller decides.
    """
    poles = np.asarray(poles, dtype=complex).reshape(-1)
    return poles[_oscillatory_index(poles)]


def underdamped_modes(sys):
    """The ``(wn, zeta)`` of every underdamped mode of `sys`.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        The system; discrete-time poles are mapped to ``log(z) / dt``.

    Returns
    -------
    list of (float, float)
        Undamped natural frequency (rad/s) and damping ratio of each mode
        of :func:`oscillatory_poles`, in its order.  ``zeta`` is 0 for a
        marginally stable pole (within rounding) and negative for an
        unstable one.
    """
    poles = continuous_poles(sys)
    # wn and zeta over the whole array, as ct.damp computes them (the
    # vectorised |s| can differ from the scalar one in the last bit).
    wn = np.abs(poles)
    real = poles.real
    rounding = (real > 0) & (real <= STABLE_RTOL * np.maximum(1.0, wn))
    # Poles at s = 0 (integrators) or -inf (discrete delays) are no modes.
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = -np.where(rounding, 0.0, real) / wn + 0.0   # no -0.0
    return [(float(wn[i]), float(zeta[i]))
            for i in _oscillatory_index(poles)]


def resonance(sys, wn, zeta):
    r"""Peak gain of each mode relative to the DC gain: :math:`|H(j
    \omega_d)| / |H(0)|` with ``wd`` the damped natural frequency (rad/s); for a plant
    with integrators (p poles at the origin) :math:`s^p H(s)` replaces ``H``.
    Several inputs or outputs use the largest singular value.  A
    discrete-time system is evaluated at :math:`z = e^{s \mathrm{dt}}`, its
    integrators are its poles at ``z = 1`` and ``((z - 1) / dt)^p``
    replaces ``s^p``."""
    A = np.asarray(sys.A, float)
    discrete = sys.isdtime(strict=True)
    origin = np.linalg.eigvals(A) - (1.0 if discrete else 0.0)
    scale = max(np.abs(np.linalg.eigvals(A)).max(initial=0.0), 1e-300)
    p = int(np.count_nonzero(np.abs(origin) <= 1e-9 * scale))

    def gain(s):
        if discrete:
            z = np.exp(s * sys.dt)
            H = np.atleast_2d(sys(z)) * ((z - 1) / sys.dt) ** p
        else:
            H = np.atleast_2d(sys(s)) * s ** p
        return np.linalg.norm(H, 2)

    # s^p H(s) at s = j eps, far below every nonzero pole; a zero at the
    # origin shows as a gain growing with eps.
    eps = 1e-7 * np.abs(wn).min()
    with np.errstate(all="ignore"):
        dc, dc10 = gain(1j * eps), gain(10j * eps)
    if not (np.isfinite(dc) and dc > 0 and dc10 < 3 * dc):
        raise ValueError(
            "mode='most_resonant' compares each mode's peak gain to the DC "
            "gain, and sys has none (a zero at the origin): give the mode "
            "index instead")
    return np.array([gain(1j * w * np.sqrt(1 - z ** 2))
                     for w, z in zip(wn, zeta)]) / dc


def choose_mode(sys, mode, modes):
    """Index into `modes` (the ``(wn, zeta)`` pairs of
    :func:`underdamped_modes`) of the mode named by `mode`: an index,
    'least_damped' (smallest damping ratio) or 'most_resonant' (largest
    :func:`resonance`)."""
    if isinstance(mode, str):
        wn = np.array([m[0] for m in modes])
        zeta = np.array([m[1] for m in modes])
        if mode == "least_damped":
            return int(np.argmin(zeta))
        if mode == "most_resonant":
            return int(np.argmax(resonance(sys, wn, zeta)))
        raise ValueError("mode must be an index, 'least_damped' or "
                         f"'most_resonant', got {mode!r}")
    # An index, checked by the caller to be an integer >= 0.
    if mode >= len(modes):
        raise ValueError(f"mode must be in [0, {len(modes) - 1}] (sys has "
                         f"{len(modes)} underdamped mode(s)), got {mode}")
    return mode
