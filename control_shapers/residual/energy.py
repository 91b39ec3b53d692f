r"""Residual energy and residual vibration of a shaped step (Sec. V).

The public functions over the closed-form engine
(:mod:`control_shapers.residual.engine`): :func:`residual_energy` is
:math:`F = \sqrt{\tfrac12 e^T Q e}` with ``e = x(T_f) - x_f`` the terminal state
error (Eqs. 15-16), :func:`residual_energy_gradient` its analytic gradient
(Eqs. 25-33), and :func:`mode_residual_vibration` the classic residual
vibration ratio of one mode of any plant.
"""

import numpy as np

from .. import _validate
from ..plants._poles import oscillatory_poles
from ..shapers.smoother import Smoother
from .engine import _chunked, _command_energy, _engine, _shaper, _squeeze

__all__ = ["residual_energy", "residual_energy_gradient",
           "mode_residual_vibration"]


def residual_energy(plant, shaper, params=None, *, t_final=None, Q=None):
    r"""Residual energy ``F`` after a step through `shaper` (Eqs. 15-17).

    :math:`F = \sqrt{\tfrac12 e^T Q e}` with ``e`` the state error about the target
    at the final time (default: the last impulse time).  For a
    :class:`MechanicalSystem`, ``Q`` is its energy (kinetic + potential +
    virtual spring); for a state-space plant, by default the modal weight
    of its lightly damped modes, :math:`F = \sqrt{\sum_k a_k^2 / 2}` with
    ``a_k`` the amplitude with which mode k rings in the output
    (``Q='output'``: the observability Gramian; see
    :func:`~control_shapers.residual_model`).  With a Gaussian-weighted
    :class:`UncertainPlant` the energy is not weighted here (the weight
    belongs to the design objective, see
    :func:`~control_shapers.minimax_design`).

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        Continuous-time plant with one input.
    shaper : Shaper or Smoother
        The step amplitudes and times (s), or a smoother (a unit step
        through it, exact: :meth:`ResidualEngine.smoother_energy`).
    params : array_like or dict, optional
        Parameter samples of an :class:`UncertainPlant`.
    t_final : float, optional
        Final time in seconds.
    Q : array_like, optional
        Residual weight of a state-space plant.

    Returns
    -------
    float or ndarray
        ``F`` (in sqrt of the energy's units), one per sample for an
        UncertainPlant.

    Examples
    --------
    >>> import control_shapers as cs
    >>> plant = cs.UncertainPlant(
    ...     lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {'k': (0.7, 1.3)})
    >>> F = cs.residual_energy(plant, cs.ZV(1.0, 0.1), {'k': [0.7, 1.0]})
    >>> F.round(4) + 0.0
    array([0.1334, 0.    ])
    """
    if not isinstance(shaper, Smoother):
        shaper = _shaper(shaper)
    # F is the root of the energy: a finite F above ~1e154 (a huge D or
    # Q) would silently come out inf.  Refused, naming the scale.
    with np.errstate(over="ignore", invalid="ignore"):
        F = _chunked(plant, params, Q, lambda engine: _command_energy(
            engine, shaper, t_final))
    if not np.all(np.isfinite(F)):
        raise ValueError("the residual energy overflows (F**2 > 1.8e308): "
                         "rescale the plant's input gain D or the weight Q")
    return _squeeze(F, plant)


def residual_energy_gradient(plant, shaper, params=None, *, t_final=None,
                             Q=None):
    """Residual energy and its analytic gradient (Eqs. 25-33).

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        Continuous-time plant with one input.
    shaper : Shaper
        The step amplitudes and times (s).
    params : array_like or dict, optional
        Parameter samples of an :class:`UncertainPlant`.
    t_final : float, optional
        Final time in seconds (default the last impulse time).
    Q : array_like, optional
        Residual weight of a state-space plant.

    Returns
    -------
    F : float or ndarray
        Residual energy (see :func:`residual_energy`).
    dF_damplitudes, dF_dtimes : ndarray
        Derivatives of ``F`` with respect to each amplitude and each time
        (per second); with the default final time the last time's
        derivative includes the final-time term of Eq. 33.  Where ``F = 0``
        the gradient of ``F`` is undefined and returned as 0.
    """
    shaper = _shaper(shaper)
    J, dJa, dJt = _chunked(plant, params, Q, lambda engine: engine.energy_squared(
        shaper.amplitudes, shaper.times, t_final, gradient=True))
    F = np.sqrt(np.maximum(J, 0))
    scale = np.divide(0.5, F, out=np.zeros_like(F), where=F > 0)[:, np.newaxis]
    return (_squeeze(F, plant), _squeeze(scale * dJa, plant),
            _squeeze(scale * dJt, plant))


def mode_residual_vibration(plant, shaper, params=None, *, mode=0):
    """Classic residual vibration ratio of one mode of any plant.

    The plant's poles (of ``A``, at each sample) give the undamped natural
    frequency ``wn`` (rad/s) and damping ratio of its underdamped modes,
    sorted by ``wn`` (repeated pole pairs count once, as in
    :func:`~control_shapers.from_plant`); the residual vibration of
    `shaper` for mode number `mode` is :meth:`Shaper.residual_vibration`
    at those values.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        Continuous-time plant with one input.
    shaper : Shaper or Smoother
        The shaper, or a smoother (its exact
        :meth:`Smoother.residual_vibration`).
    params : array_like or dict, optional
        Parameter samples of an :class:`UncertainPlant`.
    mode : int or 'least_damped'
        Mode number, sorted by undamped natural frequency (0 = slowest),
        or ``'least_damped'``: at each sample the mode of smallest damping
        ratio (the one that rings longest; on a closed loop, the flexible
        mode rather than the servo pair).

    Returns
    -------
    float or ndarray
        The ratio ``V`` (1.0 = unshaped), one per sample for an
        UncertainPlant.
    """
    if not isinstance(shaper, Smoother):
        shaper = _shaper(shaper)
    if mode != "least_damped":
        if isinstance(mode, str):
            raise ValueError("mode must be a mode number >= 0 or "
                             f"'least_damped', got {mode!r}")
        mode = _validate.count(mode, "mode", minimum=0)
    engine = _engine(plant, params)
    lam = np.linalg.eigvals(engine.A)
    wn_all, zeta_all = [], []
    for poles in lam:
        upper = oscillatory_poles(poles)
        if upper.size == 0:
            raise ValueError("the plant has no underdamped mode (no complex "
                             "pole pair): no residual vibration")
        index = int(np.argmin(-upper.real / np.abs(upper))) \
            if mode == "least_damped" else mode
        if index >= upper.size:
            raise ValueError(f"mode must be < {upper.size}, the number of "
                             f"underdamped modes, got {mode}")
        wn = np.abs(upper[index])
        if upper[index].real > 0:
            raise ValueError(f"mode {index} of the plant is unstable (pole "
                             f"{upper[index]:.4g}): no residual vibration")
        wn_all.append(wn)
        zeta_all.append(-upper[index].real / wn)
    V = shaper.residual_vibration(np.array(wn_all), np.array(zeta_all))
    return _squeeze(np.atleast_1d(V), plant)
