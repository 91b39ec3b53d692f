r"""The modes that ring: selection, modal residual weight, output Gramian.

A shaped command moves a plant from rest to rest.  What is left after it
ends is the free motion of the state error ``e = x(T_f) - x_f``.  With
:math:`A = V \operatorname{diag}(\lambda) V^{-1}` the error has modal coordinates
:math:`z_k = w_k^H e`
(``w_k^H`` the rows of ``V^-1``, so :math:`w_k^H v_k = 1`) and the output
rings as :math:`\sum_k 2 \operatorname{Re}(C v_k z_k e^{\lambda_k t})` over the
oscillatory pole
pairs.  The *modal residual weight* of this module measures the ringing
amplitude :math:`a_k = 2 |C v_k| |z_k|` of the selected (by default, lightly
damped) modes only, so that the well-damped dynamics of a closed loop,
which are part of the intended motion, do not count:

:math:`F^2 = \tfrac12 e^T Q e = \sum_k a_k^2 / 2`.

For a step through a shaper :math:`\sum_i A_i e^{-s t_i}` ending at its last
impulse ``t_n``, :math:`z_k = (c_k / \lambda_k) \sum_i A_i e^{\lambda_k (t_n - t_i)}`
with :math:`c = V^{-1} B`: so ``a_k`` is the unshaped step's ringing amplitude
:math:`2 |C v_k| |c_k / \lambda_k|` times the classic residual vibration ratio
``V_k`` of the mode (:meth:`~control_shapers.Shaper.residual_vibration`).

Every decomposition here is done on the diagonally balanced ``A``, and the
output Gramian on a time-normalised problem, so that plants from 1e-6 to
1e6 rad/s are computed to full relative accuracy.
"""

import numbers
import warnings

import control as ct
import numpy as np
import scipy.linalg

from .. import _validate, config
from ._poles import SAME_MODE_RTOL, STABLE_RTOL, oscillatory_poles
from ._realise import continuous_equivalent

__all__ = ["ringing_modes", "modal_weight"]

# Relative size below which a singular value counts as zero in the
# rigid-body tests and a weight "does not see" a mode.
_RANK_RTOL = 1e-9
# Condition number of the eigenvector basis of one mode above which the
# mode is taken as defective (a Jordan block: no modal projection).
_DEFECT_COND = 1e10
# Most negative eigenvalue, relative to the largest, a computed Gramian or
# a user weight may have and still be positive semidefinite (rounding).
_PSD_RTOL = 1e-10
# Damping ratio below which a mode counts as ringing for 1 / 1e-3 periods
# in the participation rule (an undamped mode rings for ever).
_ZETA_FLOOR = 1e-3


# -- selection ---------------------------------------------------------------

class _RingZeta(float):
    """The default threshold ``shapers.ring_zeta``, read once.

    A selection by it falls back to every oscillatory mode when none is
    that lightly damped; an explicit `zeta_max` does not.  Kept through
    :attr:`UncertainPlant.mode_selection` so that every sample of a
    design uses the same rule.
    """


def _selection_args(modes, zeta_max, omega_band):
    """Validate the selection keywords; returns them normalised.

    ``modes`` (indices) excludes the other two; without any, `zeta_max`
    is the default ``shapers.ring_zeta`` (a :class:`_RingZeta`).
    """
    if modes is not None:
        if zeta_max is not None or omega_band is not None:
            raise ct.ControlArgument(
                "modes= selects modes by index: do not combine it with "
                "zeta_max= or omega_band=")
        return _mode_indices(modes), None, None
    if omega_band is not None:
        omega_band = _band(omega_band)
    name, default = "zeta_max", isinstance(zeta_max, _RingZeta)
    if zeta_max is None and omega_band is None:
        zeta_max, name = config._get("ring_zeta"), "shapers.ring_zeta"
        default = True
    if zeta_max is not None:
        zeta_max = _validate.real_scalar(zeta_max, name)
        if not 0 <= zeta_max <= 1:
            raise ValueError(f"{name} must be in [0, 1], got {zeta_max}")
        if default:
            zeta_max = _RingZeta(zeta_max)
    return None, zeta_max, omega_band


def _mode_indices(modes):
    """Mode indices (an integer or a sequence), sorted and distinct."""
    if isinstance(modes, numbers.Integral) and not isinstance(
            modes, (bool, np.bool_)):
        modes = [modes]
    try:
        modes = [_validate.count(m, "modes", minimum=0) for m in modes]
    except TypeError:
        raise TypeError("modes must be an integer or a sequence of "
                        "integers (mode indices by increasing undamped "
                        "natural frequency)") from None
    if not modes:
        raise ValueError("modes must select at least one mode")
    return sorted(set(modes))


def _band(omega_band):
    try:
        low, high = omega_band
    except (TypeError, ValueError):
        raise TypeError("omega_band must be a pair (low, high) of "
                        "undamped natural frequencies in rad/s") from None
    low = _validate.nonnegative(low, "omega_band[0]")
    # high may be inf (every mode above low).
    if not (isinstance(high, numbers.Real) and np.isposinf(high)):
        high = _validate.positive(high, "omega_band[1]")
    if low >= high:
        raise ValueError(f"omega_band must be (low, high) with 0 <= low "
                         f"< high (rad/s), got {omega_band!r}")
    return low, high


def _describe(wn, zeta):
    return ", ".join(f"wn={w:.4g} rad/s zeta={z:.3g}"
                     for w, z in zip(wn, zeta)) or "none"


def _wn_zeta(upper):
    """Undamped natural frequencies and damping ratios of poles."""
    wn = np.abs(upper)
    return wn, -upper.real / np.where(wn > 0, wn, 1.0)


def _select(wn, zeta, modes, zeta_max, omega_band, share=None):
    """Indices of the selected modes among the modes ``(wn, zeta)`` of a
    plant (1-D, in the order of :func:`oscillatory_poles`), for the
    normalised selection of :func:`_selection_args`; raises when none is
    selected.  `share` (the modes' ringing in the output, see
    :func:`_ringing_share`; None when the output is not known) drops the
    modes under ``shapers.ring_share`` of the largest selected one,
    unless the modes are selected by index.  The rule is documented in
    :func:`ringing_modes`."""
    keep = _select_by_damping(wn, zeta, modes, zeta_max, omega_band)
    if modes is not None or share is None:
        return keep
    return keep[_participating(wn[keep], zeta[keep], np.asarray(share)[keep])]


def _participating(wn, zeta, share):
    """Boolean mask of the modes whose ringing share reaches
    ``shapers.ring_share`` of the largest one's."""
    floor = _validate.real_scalar(config._get("ring_share"),
                                  "shapers.ring_share")
    if not 0 <= floor < 1:
        raise ValueError(f"shapers.ring_share must be in [0, 1), got {floor}")
    # Amplitude times the number of periods the mode rings (1 / zeta; an
    # undamped mode counts as zeta = 1e-3).
    ring = np.asarray(share, float) / np.maximum(zeta, _ZETA_FLOOR)
    top = ring.max(initial=0.0)
    if not top > 0:
        return np.ones(ring.size, dtype=bool)
    return ring >= floor * top


def _ringing_share(A, B, C):
    r"""Unshaped unit-step ringing amplitude :math:`2 \|C \Pi_k B\| / |s_k|` of
    every oscillatory mode of ``(A, B, C)``: returns the poles (of
    :func:`oscillatory_poles` of the balanced ``A``) and the amplitudes,
    in their order (several inputs or outputs: the 2-norm of
    ``C Pi_k B``)."""
    Ab, t = _balance(A)
    lam, vr, wh = _eig(Ab)
    upper = oscillatory_poles(lam)
    return upper, _share(lam, vr, wh, upper, B / t[:, np.newaxis]
                         if np.ndim(B) == 2 else np.reshape(B, (-1, 1))
                         / t[:, np.newaxis], C * t)


def _share(lam, vr, wh, upper, Bb, Cb):
    r""":func:`_ringing_share` from the eigendecomposition of the balanced
    ``A`` and the balanced ``B``, ``C``: :math:`\|C v_k\| \|w_k^H B\|` for a
    simple pole, the projector of a repeated one."""
    Bb = np.asarray(Bb, float).reshape(vr.shape[0], -1)
    out = np.empty(upper.size)
    for k, p in enumerate(upper):
        cluster = np.flatnonzero(np.abs(lam - p) <= SAME_MODE_RTOL * abs(p))
        if cluster.size == 1:
            i = cluster[0]
            gain = np.linalg.norm(Cb @ vr[:, i]) * np.linalg.norm(wh[i] @ Bb)
        else:
            gain = np.linalg.norm(Cb @ _projector(lam, vr, wh, p, k) @ Bb, 2)
        out[k] = 2 * gain / abs(p)
    return out


def _mode_share(sys, wn, zeta):
    """The ringing share (see :func:`_ringing_share`) of the modes
    ``(wn, zeta)`` (1-D) of the state-space plant `sys` (a sampled one is
    read as its continuous-time equivalent), for the `share` of
    :func:`_ringing_index`; None when `sys` is not a state-space model
    (a :class:`~control_shapers.MechanicalSystem`: its energy sees every
    mode) or is sampled without a continuous-time equivalent."""
    if not isinstance(sys, (ct.StateSpace, ct.TransferFunction)):
        return None
    try:
        A, B, C = _state_space(sys)
    except ValueError:
        # A sampled plant without a continuous-time equivalent (a pole on
        # the negative real axis): its modes are read from its poles.
        return None
    upper, share = _ringing_share(A, B, C)
    wn, zeta = np.asarray(wn, float), np.asarray(zeta, float)
    if upper.size == 0:
        return np.ones(wn.size)
    poles = wn * (-zeta + 1j * np.sqrt(np.clip(1 - zeta ** 2, 0, None)))
    # The same poles, possibly computed apart: match each to the nearest.
    return share[np.argmin(np.abs(poles[:, None] - upper[None, :]), axis=1)]


def _plant_share(plant, wn, zeta):
    """:func:`_mode_share` of the modes ``(wn, zeta)`` (1-D) of any plant:
    an UncertainPlant's at its nominal parameters (the modes the
    designers select on); designers apply the rule through
    :func:`_plant_ringing_index`."""
    if hasattr(plant, "residual_models") and hasattr(plant, "plant"):
        plant = plant.plant()
    return _mode_share(plant, wn, zeta)


def _plant_ringing_index(plant, wn, zeta, **selection):
    """:func:`_ringing_index` of the modes ``(wn, zeta)`` (1-D) of `plant`
    with their share of its output: the rule every designer applies to
    the nominal modes (no share is computed when the user names the
    modes)."""
    share = None if selection.get("modes") is not None else \
        _plant_share(plant, wn, zeta)
    return _ringing_index(wn, zeta, share=share, **selection)


def _select_by_damping(wn, zeta, modes, zeta_max, omega_band):
    """:func:`_select` by index, damping and band only."""
    wn, zeta = np.asarray(wn, float), np.asarray(zeta, float)
    if modes is not None:
        if wn.size == 0 or modes[-1] >= wn.size:
            raise ValueError(
                f"modes must be indices in [0, {wn.size - 1}] (the plant "
                f"has {wn.size} oscillatory mode(s): {_describe(wn, zeta)}), "
                f"got {modes}")
        return np.array(modes, dtype=int)
    keep = np.ones(wn.size, dtype=bool)
    if zeta_max is not None:
        keep &= zeta <= zeta_max
    if omega_band is not None:
        keep &= (wn >= omega_band[0]) & (wn <= omega_band[1])
    if not keep.any() and isinstance(zeta_max, _RingZeta):
        # No mode is lightly damped: all of them ring (a little).
        keep[:] = True
    if not keep.any():
        rule = []
        if zeta_max is not None:
            rule.append(f"damping ratio <= {zeta_max:g}")
        if omega_band is not None:
            rule.append(f"undamped natural frequency in [{omega_band[0]:g}, "
                        f"{omega_band[1]:g}] rad/s")
        raise ValueError(
            "the plant has no lightly damped mode to shape (no oscillatory "
            f"pole pair with {' and '.join(rule)}; its oscillatory modes: "
            f"{_describe(wn, zeta)}): pass Q= (a weight of the state error, "
            "or Q='output' for the output energy) or choose the modes with "
            "modes=, zeta_max= or omega_band=")
    return np.flatnonzero(keep)


def _ringing_index(wn, zeta, modes=None, zeta_max=None, omega_band=None,
                   share=None):
    """The one rule: indices of the modes that ring among the modes
    ``(wn, zeta)`` of a plant, selection keywords as given by the user
    (see :func:`ringing_modes`); `share` the modes' ringing in the output
    (:func:`_ringing_share`, or :func:`ringing_share` of a plant), when
    known."""
    return _select(wn, zeta, *_selection_args(modes, zeta_max, omega_band),
                   share=share)


def _balance(A):
    """Diagonal similarity :math:`A_b = T^{-1} A T`; returns ``A_b`` and ``t``
    (the diagonal of ``T``).  Powers of two: exact."""
    if A.shape[0] == 0:
        return A, np.ones(0)
    Ab, (t, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    return Ab, t


def _eig(Ab):
    r"""Eigenvalues, right eigenvectors and the dual basis ``W^H`` (rows
    ``w_k^H`` with :math:`w_k^H v_j = \delta_{kj}`) of a balanced matrix.

    :math:`W^H = V^{-1}` when ``V`` is well conditioned; otherwise (a defective
    eigenvalue elsewhere, such as the Jordan block of a rigid body) the
    left eigenvectors are computed separately and only pairs of one
    eigenvalue are matched, in :func:`_projector`.
    """
    with np.errstate(all="ignore"):
        lam, vr = np.linalg.eig(Ab)
        vr = vr.astype(complex, copy=False)
        try:
            wh = np.linalg.inv(vr)
            cond = np.abs(vr).sum(axis=0).max() * np.abs(wh).sum(axis=0).max()
        except np.linalg.LinAlgError:
            cond = np.inf
    if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(vr))):
        raise ValueError("the plant's A has no finite eigendecomposition")
    if np.isfinite(cond) and cond < _DEFECT_COND:
        return lam, vr, wh
    with np.errstate(all="ignore"):
        lam, vl, vr = scipy.linalg.eig(Ab, left=True, right=True)
    return lam, vr, vl.conj().T


def _projector(lam, vr, wh, p, k):
    """Spectral projector of the eigenvalues of `lam` within the mode
    tolerance of pole `p` (mode number `k`, for messages)."""
    cluster = np.flatnonzero(np.abs(lam - p) <= SAME_MODE_RTOL * abs(p))
    Vc, Wc = vr[:, cluster], wh[cluster, :]
    S = Wc @ Vc
    # S is the identity when wh = V^-1; the left eigenvectors of a
    # defective matrix need the normalisation w^H v = 1 (and fail it
    # when this mode itself is defective).
    if np.linalg.cond(S) > _DEFECT_COND:
        raise ValueError(
            f"mode {k} of the plant (pole {p:.4g}) is defective (a repeated "
            "pole without independent eigenvectors): it has no modal "
            "projection; pass Q=")
    return Vc @ np.linalg.solve(S, Wc)


def _selected_projectors(A, C, modes=None, zeta_max=None, omega_band=None,
                         B=None):
    r"""Output maps :math:`P_k = C \Pi_k` of the spectral projectors of the
    selected modes (with the input `B`, by their share of the ringing
    too).

    Returns ``(upper, P)``: the representative pole of each selected mode
    and a list of complex (p, n) arrays in the original coordinates, so
    that the ringing amplitude of mode k is :math:`2 \|P_k e\|`.
    """
    Ab, t = _balance(A)
    Cb = C * t
    lam, vr, wh = _eig(Ab)
    upper = oscillatory_poles(lam)
    share = None if B is None else _share(
        lam, vr, wh, upper, np.reshape(B, (A.shape[0], -1)) / t[:, None], Cb)
    chosen = _select(*_wn_zeta(upper), modes, zeta_max, omega_band,
                     share=share)
    out = []
    for k in chosen:
        p = upper[k]
        # A real part within rounding of zero is an undamped mode.
        if p.real > STABLE_RTOL * max(1.0, abs(p)):
            raise ValueError(
                f"mode {k} of the plant is unstable (pole {p:.4g}): it has no "
                "residual vibration to shape; stabilise the plant (close "
                "the loop) first, or pass Q=")
        # e_b = e / t in balanced coordinates.
        out.append((Cb @ _projector(lam, vr, wh, p, k)) / t)
    return upper[chosen], out


def _modal_weight(A, C, B=None, **selection):
    """The modal weight ``Q`` (n, n) and the selected poles (of the
    modes that ring in the output of input `B`, when given)."""
    poles, projectors = _selected_projectors(A, C, B=B, **selection)
    n = A.shape[0]
    Q = np.zeros((n, n))
    for P in projectors:
        # ||P e||^2 = ||Re(P) e||^2 + ||Im(P) e||^2 for a real e: rank 2
        # per output, real symmetric PSD by construction.
        Q += 4.0 * (P.real.T @ P.real + P.imag.T @ P.imag)
    Q = (Q + Q.T) / 2
    if not np.any(Q):
        raise ValueError(
            "the output sees none of the selected modes (C v_k = 0): the "
            "residual would be 0 for every command; pass Q= or select other "
            "modes")
    return Q, poles


def _output_gramian(A, C):
    r"""Observability Gramian :math:`\int e^{A^T t} C^T C e^{A t} \,\mathrm{d}t` of a
    stable ``(A, C)``, solved on the balanced, time-normalised problem and
    checked to be positive semidefinite."""
    Ab, t = _balance(A)
    Cb = C * t
    w0 = np.abs(np.linalg.eigvals(Ab)).max(initial=0.0)
    cn = np.linalg.norm(Cb)
    if w0 == 0 or cn == 0:
        return np.zeros_like(A)
    Ah, Ch = Ab / w0, Cb / cn
    with warnings.catch_warnings():
        # scipy warns (and perturbs the problem) when an eigenvalue pair
        # nearly sums to zero: the Gramian is then not to be trusted.
        warnings.simplefilter("error", RuntimeWarning)
        try:
            Qh = scipy.linalg.solve_continuous_lyapunov(Ah.T, -Ch.T @ Ch)
        except (RuntimeWarning, scipy.linalg.LinAlgError) as exc:
            raise ValueError(
                "the output Gramian of the plant cannot be computed (poles "
                f"too close to the imaginary axis: {exc}); pass Q= or use "
                "the default modal weight") from None
    Qh = (Qh + Qh.T) / 2
    eig = np.linalg.eigvalsh(Qh) if Qh.size else np.zeros(1)
    if not np.all(np.isfinite(Qh)) or eig[0] < -_PSD_RTOL * max(eig[-1], 0):
        raise ValueError(
            "the output Gramian of the plant came out indefinite (smallest "
            f"eigenvalue {eig[0]:.3g}, largest {eig[-1]:.3g}): the plant is "
            "too close to instability; pass Q=")
    Qb = Qh * (cn ** 2 / w0)
    return Qb / np.outer(t, t)


def _seen(Qb, vr):
    """:math:`v_k^H Q v_k` of every unit eigenvector (columns of `vr`), in
    the balanced coordinates of both, relative to the largest eigenvalue
    of ``Q``."""
    v = vr / np.linalg.norm(vr, axis=0)
    top = np.abs(Qb).max(initial=0.0) * Qb.shape[0]
    return np.einsum("ik,ij,jk->k", v.conj(), Qb, v).real / max(top, 1e-300)


def _check_user_weight(Q, A, name="Q"):
    r"""Refuse a weight that is not symmetric PSD, or that sees none of the
    plant's oscillatory modes (:math:`v_k^H Q v_k \approx 0` for all of them)."""
    if np.any(np.abs(Q - Q.T) > 1e-8 + 1e-5 * np.abs(Q.T)):
        raise ValueError(f"{name} must be symmetric (it weights the state "
                         "error as 1/2 e^T Q e)")
    if A.shape[0] == 0:
        return
    # Both checks in the balanced coordinates x = T x_b: Q_b = T Q T.
    Ab, t = _balance(A)
    Qb = (Q + Q.T) / 2 * np.outer(t, t)
    eig = np.linalg.eigvalsh(Qb)
    if eig[-1] <= 0 or eig[0] < -_PSD_RTOL * eig[-1]:
        raise ValueError(
            f"{name} must be positive semidefinite and nonzero, got "
            f"eigenvalues in [{eig[0]:.3g}, {eig[-1]:.3g}] (balanced "
            "coordinates)")
    lam, vr, _ = _eig(Ab)
    osc = lam.imag > 1e-9 * np.maximum(1.0, np.abs(lam))
    if osc.any() and np.all(_seen(Qb, vr[:, osc]) <= _RANK_RTOL):
        raise ValueError(
            f"{name} sees none of the plant's oscillatory modes (v_k^H Q v_k "
            "~ 0 for every mode): the residual would not measure any "
            "vibration")


def _square_weight(Q, n):
    """A user weight as a finite real (n, n) array."""
    try:
        Q = np.asarray(Q, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("Q must be None, 'output' or an n x n array of real "
                        "numbers") from None
    Q = np.atleast_2d(Q)
    if Q.shape != (n, n):
        raise ct.ControlDimension(f"Q must be {n}x{n}, got shape {Q.shape}")
    if not np.all(np.isfinite(Q)):
        raise ValueError("Q must be finite")
    return Q


def _state_space_weight(A, C, Q, stable, selection, B=None):
    """The weight ``Q`` of a state-space plant (see ``residual_model``):
    `Q` None (modal, of the modes that ring in the output of input `B`),
    'output' or an array; `selection` the keywords
    ``(modes, zeta_max, omega_band)``."""
    explicit = Q is not None
    if explicit and any(s is not None for s in selection):
        raise ct.ControlArgument(
            "modes=, zeta_max= and omega_band= select the modes of the "
            "default modal weight: do not combine them with Q=")
    if Q is None:
        return _modal_weight(A, C, B, **dict(zip(
            ("modes", "zeta_max", "omega_band"),
            _selection_args(*selection))))[0]
    if isinstance(Q, str):
        if Q != "output":
            raise ValueError(f"Q must be None, 'output' or an n x n array, "
                             f"got {Q!r}")
        if not stable:
            raise ValueError(
                "the output weight (observability Gramian) needs a stable "
                "plant; pass Q= (an n x n positive semidefinite weight) or "
                "use the default modal weight")
        return _output_gramian(A, C)
    Q = _square_weight(Q, A.shape[0])
    # The gradients use Q e for d(e^T Q e / 2): Q must be symmetric.
    _check_user_weight(Q, A)
    return (Q + Q.T) / 2


def _weight_options(Q, vectorized, modes, zeta_max, omega_band):
    """Check an UncertainPlant's weight keywords; returns whether modes
    were selected explicitly and the selection, with the default
    ``zeta_max`` read once (every sample of a design uses one rule)."""
    selected = any(v is not None for v in (modes, zeta_max, omega_band))
    if vectorized and (Q is not None or selected):
        raise ct.ControlArgument(
            "Q is for state-space plants (and so is the mode selection); a "
            "vectorized build returns MechanicalSystems, whose weight is "
            "their energy")
    if Q is not None and selected:
        raise ct.ControlArgument(
            "modes=, zeta_max= and omega_band= select the modes of the "
            "default modal weight: do not combine them with Q=")
    if Q is None and not vectorized:
        modes, zeta_max, omega_band = _selection_args(
            modes, zeta_max, omega_band)
    return selected, (modes, zeta_max, omega_band)


def _rigid_body(A, B, Q):
    """True if `A` has a pole at the origin that `B` excites and `Q` sees
    (PBH rank tests at s = 0, on the balanced, normalised matrices)."""
    n = A.shape[0]
    if n == 0:
        return False
    Ab, t = _balance(A)
    na = np.linalg.norm(Ab)
    if na == 0:
        return bool(np.any(B) and np.any(Q))
    An = Ab / na
    Bn = (B / t).reshape(n, -1)
    Qn = Q * np.outer(t, t)
    if not (np.any(Bn) and np.any(Qn)):
        return False
    Bn, Qn = Bn / np.abs(Bn).max(), Qn / np.abs(Qn).max()
    sv = np.linalg.svd(An, compute_uv=False)
    if sv[-1] > _RANK_RTOL:
        return False
    reach = np.linalg.svd(np.hstack([An, Bn]), compute_uv=False)[n - 1]
    seen = np.linalg.svd(np.vstack([An, Qn]), compute_uv=False)[n - 1]
    return bool(reach > _RANK_RTOL and seen > _RANK_RTOL)


def _refuse_rigid_body(plant, caller):
    """Raise ValueError if a plant has a rigid-body mode on the
    input-to-residual path.

    A filter whose amplitudes sum to 1 ends at a nonzero command level: a
    pole at the origin driven by it keeps moving (force on a free mass)
    and the plant is at rest only at the final time.  Used by
    ``minimax_design`` and the tolerance design.

    Parameters
    ----------
    plant : UncertainPlant or tuple
        An uncertain plant (its nominal model is checked) or the arrays
        ``(A, B, Q)`` of one model (see ``residual_model``).
    caller : str
        Name of the refusing function, for the message.
    """
    if hasattr(plant, "residual_models"):
        A, B, Q = (a[0] for a in plant.residual_models(None)[:3])
    else:
        A, B, Q = (np.asarray(a, dtype=float) for a in plant[:3])
    if _rigid_body(A, B, Q):
        raise ValueError(
            f"{caller}: the plant has a rigid-body mode (a pole at the "
            "origin that the input drives and the residual weight sees), so "
            "no filter ending at a nonzero command leaves it at rest: shape "
            "the reference of a closed loop, or use bangbang_design for an "
            "open-loop move")


def _nominal_ringing_poles(A, Q, selection=None):
    """Poles (one per mode, by wn) of the modes that ring (the rule of
    :func:`ringing_modes` with the keywords `selection`, such as an
    UncertainPlant's ``mode_selection``; default the default rule) among
    the oscillatory modes the weight `Q` sees; if the rule selects none
    of those, every mode `Q` sees.  The modes an initial guess must
    cancel."""
    Ab, t = _balance(A)
    lam, vr, _ = _eig(Ab)
    upper = oscillatory_poles(lam)
    if upper.size == 0:
        return upper
    index = [int(np.argmin(np.abs(lam - p))) for p in upper]
    seen = _seen((Q + Q.T) / 2 * np.outer(t, t), vr[:, index]) > _RANK_RTOL
    ring = np.zeros(upper.size, dtype=bool)
    try:
        ring[_ringing_index(*_wn_zeta(upper), **(selection or {}))] = True
    except ValueError:
        # An explicit selection of modes Q does not see (Q given).
        pass
    return upper[seen & ring] if np.any(seen & ring) else upper[seen]


def _mode_table(A, where):
    """Every mode of every sample: ``wn, zeta`` (N, m) of the oscillatory
    poles of the state matrices `A` (N, n, n), by the rule of
    :func:`oscillatory_poles` (real poles, rigid bodies included, are no
    modes; repeated pairs count once); zeta of a marginally stable pole is
    0.  Refuses an unstable mode and a number of modes that changes over
    the samples; `where` names the samples in messages."""
    A = np.asarray(A, dtype=float)
    lam = np.linalg.eigvals(A.reshape((-1,) + A.shape[-2:]))
    scale = np.maximum(np.abs(lam).max(axis=-1, keepdims=True), 1e-300)
    # Undamped modes (real part zero up to rounding) are allowed.
    if np.any(lam.real > 1e-12 * scale):
        raise ValueError(
            f"the plant is unstable at {where} (a pole with positive real "
            "part): the residual vibration ratio is defined for stable "
            "and undamped modes only")
    upper = [oscillatory_poles(row) for row in lam]
    counts = sorted({u.size for u in upper})
    if counts[0] == 0:
        raise ValueError(f"the plant has no underdamped mode at {where} "
                         "(no complex pole pair)")
    if len(counts) > 1:
        raise ValueError(
            "the number of underdamped modes changes over the box (from "
            f"{counts[0]} to {counts[-1]}): narrow the bounds so that "
            "every sample has the same modes")
    upper = np.array(upper)
    wn = np.abs(upper)
    return wn, np.clip(-upper.real / wn, 0.0, None)


def _state_space(sys):
    """``A, B, C`` of `sys` (of the continuous-time equivalent of a
    sampled plant, in its state coordinates)."""
    sys = continuous_equivalent(_validate.statespace(sys, "sys"), "sys")
    return tuple(np.asarray(m, float) for m in (sys.A, sys.B, sys.C))


def ringing_modes(sys, *, modes=None, zeta_max=None, omega_band=None):
    r"""Undamped natural frequencies and damping of the modes that ring.

    This is the package's one rule for the modes that ring; every user
    applies it: the default residual weight
    (:func:`~control_shapers.residual_model`, :func:`modal_weight`),
    :func:`~control_shapers.from_plant` (its default mode is the first
    selected one), :func:`~control_shapers.tolerance_design` and
    :func:`~control_shapers.mode_samples`,
    :func:`~control_shapers.compare_shapers` and the initial guess of
    :func:`~control_shapers.minimax_design`.

    * **Modes.** One per oscillatory pole pair ``s`` (:math:`\operatorname{Im}
      s > 10^{-9} \max(1, |s|)`, repeated pairs within :math:`10^{-5} |s|` counted
      once), of
      undamped natural frequency :math:`\omega_n = |s|` (rad/s) and damping ratio
      :math:`\zeta = -\operatorname{Re} s / |s|`, sorted by ``wn`` and then ``zeta``.
      Real
      poles, a rigid body's poles at the origin included, are no modes.
    * **Default.** The modes with ``zeta <= shapers.ring_zeta`` (0.3):
      the well-damped dynamics of a closed loop (its servo pair) are part
      of the intended motion.  If no mode is that lightly damped, every
      mode rings.
    * **Explicit selection.** By index (`modes`, among all modes
      whatever their damping), by damping (`zeta_max`) or by band
      (`omega_band`), and both of the last two together; a selection
      that selects nothing raises.
    * **Uncertain plants.** ``tolerance_design``, ``compare_shapers``
      and the initial guess select on the nominal plant (with the
      plant's :attr:`~control_shapers.UncertainPlant.mode_selection`)
      and follow the selected modes by index over the box, whose number
      of modes must not change; the default weight applies the rule to
      each sample.
    * **Participation.** Unless modes are selected by index, a mode
      rings only if the output sees it: its unshaped unit-step ringing
      amplitude :math:`2 \|C \Pi_k B\| / |s_k|` (``Pi_k`` its spectral
      projector) times the number of periods it rings, ``1 / zeta``
      (``zeta`` at least 1e-3), must reach ``shapers.ring_share`` (1e-3)
      of the largest selected mode's.  A pole nearly cancelled by a
      zero, or the artefact poles of a high-order Pade delay, do not
      ring; a positive shaper leaves such a mode at most that fraction
      of the dominant ringing.  A design's initial guess cancels only
      selected modes that its residual weight sees (the default weight
      sees exactly the selected ones); ``from_plant`` refuses a mode that
      a zero cancels.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        The plant (a sampled one is read as its continuous-time
        zero-order-hold equivalent).
    modes : int or sequence of int, optional
        Select modes by index (0 = lowest undamped natural frequency,
        among all oscillatory modes whatever their damping).  Excludes
        `zeta_max` and `omega_band`.
    zeta_max : float, optional
        Select the modes with damping ratio ``<= zeta_max`` (in [0, 1]).
        Default ``shapers.ring_zeta`` (0.3), or every mode if none is
        that lightly damped, when neither `modes` nor `omega_band` is
        given.
    omega_band : (float, float), optional
        Select the modes whose undamped natural frequency (rad/s) lies in
        ``[low, high]`` (``high`` may be ``inf``); with `zeta_max` too,
        both rules apply.

    Returns
    -------
    wn : ndarray
        Undamped natural frequencies of the selected modes (rad/s).
    zeta : ndarray
        Their damping ratios.

    Raises
    ------
    ValueError
        If no mode is selected, or an argument is out of range.

    Examples
    --------
    A servo pair (zeta 0.6) and a flexible mode (zeta 0.02):

    >>> import control as ct
    >>> import control_shapers as cs
    >>> sys = ct.tf([4], [1, 2.4, 4]) * ct.tf([400], [1, 0.8, 400])
    >>> wn, zeta = cs.ringing_modes(sys)
    >>> wn.round(6), zeta.round(6)
    (array([20.]), array([0.02]))
    >>> cs.ringing_modes(sys, modes=0)[0].round(6)
    array([2.])
    """
    A, B, C = _state_space(sys)
    args = _selection_args(modes, zeta_max, omega_band)
    upper, share = _ringing_share(A, B, C)
    wn, zeta = _wn_zeta(upper)
    chosen = _select(wn, zeta, *args, share=share)
    return wn[chosen], zeta[chosen]


def modal_weight(sys, *, modes=None, zeta_max=None, omega_band=None):
    r"""Modal residual weight of the selected modes of a plant.

    The real symmetric positive semidefinite ``Q`` (rank 2 per selected
    mode and output) such that :math:`\tfrac12 e^T Q e = \sum_k a_k^2 / 2` for a
    state error ``e``, where :math:`a_k = 2 \|C v_k\| |w_k^H e|` is the
    amplitude with which mode k then rings in the output (see
    :func:`~control_shapers.residual_model`).  It is the default weight of
    state-space plants.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous-time plant; several outputs use the 2-norm of
        :math:`C v_k`.
    modes, zeta_max, omega_band : optional
        The mode selection (see :func:`ringing_modes`).

    Returns
    -------
    ndarray
        ``Q`` (n, n), in the state coordinates of ``control.ss(sys)``.

    Examples
    --------
    >>> import numpy as np
    >>> import control as ct
    >>> import control_shapers as cs
    >>> sys = ct.ss(ct.tf([1], [1, 0.2, 1]))
    >>> Q = cs.modal_weight(sys)
    >>> bool(np.allclose(Q, Q.T)), int(np.linalg.matrix_rank(Q))
    (True, 2)
    """
    A, B, C = _state_space(sys)
    return _modal_weight(A, C, B, **dict(zip(
        ("modes", "zeta_max", "omega_band"),
        _selection_args(modes, zeta_max, omega_band))))[0]

