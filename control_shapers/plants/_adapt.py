"""The plant adapter: every accepted plant kind converted once, at the
public entry point, into the form the code below it needs.

The accepted kinds are ``control.StateSpace``, a SISO
``control.TransferFunction``, :class:`~control_shapers.MechanicalSystem`
and :class:`~control_shapers.UncertainPlant`.  Two forms come out, as
python-control's ``_convert_to_statespace`` gives one:

* :func:`as_statespace`: one fixed plant as a ``control.StateSpace`` (for
  simulation and the pole-based mode rule);
* :func:`as_residual_models`: any plant as the stacked residual models
  ``(A, B, Q, x_f, scaled)`` with a leading sample axis (for the residual
  engine), and the state scaling of a balanced fixed plant;

and, for the mode tables of the designers, :func:`as_state_matrices`:
the state matrices of every sample, without forming a residual weight.

Both hand the engine the realisation of :mod:`._realise`: a sampled
(``ct.c2d``) plant becomes its continuous-time equivalent, and the state
is balanced (a diagonal similarity, exact), so that an ill-conditioned
realisation (a high-order Pade delay) does not overflow.  A fixed plant's
``Q`` and ``target`` are given in its own state coordinates and are
carried over.

Wrong types raise ``TypeError`` naming the argument; a MIMO transfer
function raises ``control.ControlMIMONotImplemented`` (pass a
StateSpace).
"""

import contextlib

import control as ct
import numpy as np

from .. import _validate
from ._realise import realise
from .mechanical import MechanicalSystem, _residual_blocks
from .uncertain import UncertainPlant

# A private module: these helpers are internal, not the package's API.
__all__ = []

_KINDS = ("an UncertainPlant, a MechanicalSystem or a python-control "
          "StateSpace/TransferFunction")


def as_statespace(plant, name="plant"):
    """One fixed plant as a ``control.StateSpace``.

    Parameters
    ----------
    plant : StateSpace, TransferFunction or MechanicalSystem
        The plant; a MechanicalSystem becomes :meth:`MechanicalSystem.to_ss`
        (state ``[y, y']``, outputs ``y``).
    name : str
        The argument's name, for messages.

    Returns
    -------
    control.StateSpace
    """
    if isinstance(plant, MechanicalSystem):
        return plant.to_ss()
    if isinstance(plant, UncertainPlant):
        raise TypeError(f"{name} must be one plant, not an UncertainPlant "
                        f"(pass {name}.plant() for its nominal plant)")
    if isinstance(plant, (ct.StateSpace, ct.TransferFunction)):
        return _validate.statespace(plant, name)
    raise TypeError(f"{name} must be a control.StateSpace, "
                    "control.TransferFunction or control_shapers."
                    f"MechanicalSystem, got {type(plant).__name__}")


def as_residual_models(plant, params=None, *, name="plant", Q=None,
                       target=None, cache=True):
    """Any plant as stacked residual models.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The plant.
    params : array_like or dict, optional
        Samples of an UncertainPlant (default its nominal parameters);
        refused for a fixed plant.
    name : str
        The argument's name, for messages.
    Q, target : optional
        The weight and target of a fixed plant (see
        :func:`~control_shapers.residual_model`); an UncertainPlant holds
        its own.
    cache : bool
        Use an UncertainPlant's model cache.

    Returns
    -------
    models : ResidualModels
        ``(A, B, Q, x_f, scaled)`` with a leading sample axis (length 1
        for a fixed plant).
    params : ndarray (N, nparams) or None
        The samples of an UncertainPlant, None for a fixed plant.
    scaling : ndarray (n,) or None
        For a fixed plant whose realisation was balanced, the state
        scaling ``t`` (its states are ``x = t * x_b``); None otherwise.
    """
    if isinstance(plant, UncertainPlant):
        if Q is not None or target is not None:
            raise ct.ControlArgument("give Q and target to the UncertainPlant")
        params = plant.as_params(params)
        return plant.residual_models(params, cache=cache), params, None
    if params is not None:
        raise ct.ControlArgument("params are only for an UncertainPlant")
    if not isinstance(plant, (MechanicalSystem, ct.StateSpace,
                              ct.TransferFunction)):
        raise TypeError(f"{name} must be {_KINDS}, got "
                        f"{type(plant).__name__}")
    scaling = None
    if not isinstance(plant, MechanicalSystem):
        plant, Q, target, t = _realised(plant, Q, target, name)
        scaling = None if np.all(t == 1) else t
    return _residual_blocks(plant, Q=Q, target=target), None, scaling


def _realised(plant, Q, target, name):
    r"""A state-space plant in the engine's realisation, with its weight
    and target moved to the balanced coordinates :math:`x = \operatorname{diag}(t)
    x_b`."""
    sys, t = realise(_validate.statespace(plant, name), name)
    n = t.size
    if np.all(t == 1):
        return sys, Q, target, t
    # Malformed Q or target: residual_model names the problem.
    if Q is not None and not isinstance(Q, str):
        with contextlib.suppress(TypeError, ValueError):
            Qa = np.asarray(Q, dtype=float)
            if Qa.shape == (n, n):
                Q = Qa * np.outer(t, t)
    if target is not None:
        with contextlib.suppress(TypeError, ValueError):
            xa = np.asarray(target, dtype=float)
            if xa.size == n:
                target = xa.reshape(-1) / t
    return sys, Q, target, t


def as_state_matrices(plant, params=None, *, name="plant"):
    """Any plant's state matrices ``A`` (N, n, n), one per sample.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The plant; a MechanicalSystem may hold stacked samples, a
        sampled state-space plant gives its continuous-time equivalent.
    params : array_like or dict, optional
        Samples of an UncertainPlant (default its nominal parameters);
        ignored for a fixed plant.
    name : str
        The argument's name, for messages.

    Returns
    -------
    ndarray (N, n, n)
        In the realisation of :mod:`._realise` (continuous time,
        balanced).
    """
    if isinstance(plant, UncertainPlant):
        return np.asarray(plant.residual_models(params)[0], dtype=float)
    if isinstance(plant, MechanicalSystem):
        A = plant._state_matrices()[0]
    else:
        A = realise(as_statespace(plant, name), name)[0].A
    A = np.asarray(A, dtype=float)
    return A.reshape((-1,) + A.shape[-2:])
