"""Plants and their uncertain parameters.

Two kinds of plant feed the residual engine:

* :class:`MechanicalSystem`, the paper's Eq. 13, ``M y'' + C y' + K y = D r``,
  whose residual pseudo-energy (Eqs. 15-16) is kinetic plus potential
  energy about the target, plus a virtual spring for rigid-body modes;
* any python-control ``StateSpace`` or SISO ``TransferFunction``, whose
  residual cost is a quadratic form of the state error with a weight ``Q``
  (by default the modal weight of its lightly damped modes, see
  :mod:`~control_shapers.plants.modes`).

:class:`UncertainPlant` maps uncertain parameters (in a box, Eq. 14) to
plants, provides grids and samples of the box, and the Gaussian weighting
of Eq. 17.
"""


import control as ct
import numpy as np

from .. import _validate
from . import modes as modal
from ._matrices import (
    _batch_matrix,
    _batch_vector,
    _dof,
    _exceeds,
    _is_symmetric,
    _positive_definite,
    _smallest_eigenvalue,
    _solve_stack,
    _square,
    absmax,
    exactly_symmetric,
)
from ._models import energy_weight, mechanical_models, state_matrices, state_models

__all__ = ["MechanicalSystem", "residual_model"]


class MechanicalSystem:
    r"""Second-order mechanical model :math:`M \ddot y + C \dot y + K y = D r` (Eq. 13).

    Parameters
    ----------
    M, C, K : float or array_like
        Mass, damping and stiffness matrices (n x n; scalars for one
        degree of freedom), in consistent units (e.g. kg, N s/m, N/m).
        `M` must be symmetric positive definite, `K` symmetric positive
        semidefinite.  A stack of N matrices (N x n x n; for one degree
        of freedom a 1-D array of N values) describes N systems at once,
        which is what a vectorised :class:`UncertainPlant` builds.
    D : float or array_like
        Input matrix (n, or n x 1; N x n for a stack): how the command
        ``r`` enters.
    target : array_like, optional
        Final displacements ``y_f`` (n,).  Default: the static
        equilibrium :math:`K^{-1} D` for a unit command, scaled by the final
        command level (the sum of the step amplitudes).  Required when
        `K` is singular (rigid-body modes).
    virtual_spring : float or array_like, optional
        The virtual spring ``R`` of Eq. 16 whose potential energy
        :math:`\tfrac12 e^T R e` is added so that the energy is positive definite
        for rigid-body modes: a matrix (n x n), or per-coordinate
        stiffnesses (n,) placed on the diagonal.
    name : str, optional
        Name of the system (used for ``to_ss``).

    Notes
    -----
    The matrices are validated at construction and then read-only (build
    a new system to change them): the residual engine and the model
    caches of :class:`UncertainPlant` rely on them.

    The state is :math:`x = [y, \dot y]` and the residual pseudo-energy at the end
    of a move is

    :math:`F = \sqrt{\tfrac12 e'^T M e' + \tfrac12 e^T K e + \tfrac12 e^T R e}`,
    ``e = y - y_f``, i.e. :math:`F = \sqrt{\tfrac12 (x - x_f)^T Q (x - x_f)}` with
    ``Q = blockdiag(K + R, M)``.

    Examples
    --------
    The paper's spring-mass-dashpot, :math:`m \ddot y + c \dot y + k y = k r`:

    >>> import control_shapers as cs
    >>> plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    >>> plant.to_ss().nstates
    2

    The floating oscillator of Example B, with a virtual spring on the
    rigid-body coordinate:

    >>> k = 1.0
    >>> oscillator = cs.MechanicalSystem(
    ...     [[1, 0], [0, 1]], [[0, 0], [0, 0]], [[k, -k], [-k, k]], [1, 0],
    ...     target=[1, 1], virtual_spring=[1, 0])
    >>> oscillator.ndof
    2
    """

    def __init__(self, M, C, K, D, *, target=None, virtual_spring=None,
                 name=None):
        n = _dof(M, C, K)
        self.M = _batch_matrix(M, "M", n)
        self.C = _batch_matrix(C, "C", n)
        self.K = _batch_matrix(K, "K", n)
        self.D = _batch_vector(D, "D", n)
        if name is not None and not isinstance(name, str):
            raise TypeError("name must be a string")
        self.name = name
        y_target = None if target is None else \
            _batch_vector(target, "target", n)
        lead = [a.shape[0] for a in (self.M, self.C, self.K) if a.ndim == 3]
        lead += [v.shape[0] for v in (self.D, y_target)
                 if v is not None and v.ndim == 2]
        if len(set(lead) - {1}) > 1:
            raise ct.ControlDimension(
                "stacked M, C, K, D and target must have one batch length, "
                f"got {lead}")
        self.batch_size = max(lead) if lead else None
        _positive_definite(self.M, "M")
        if virtual_spring is None:
            R = np.zeros((n, n))
        else:
            R = _validate.real_array(virtual_spring, "virtual_spring")
            if R.ndim <= 1 and R.size not in (1, n):
                raise ct.ControlDimension(
                    f"virtual_spring must be a stiffness, {n} stiffnesses "
                    f"(one per coordinate) or a {n}x{n} matrix, got shape "
                    f"{R.shape}")
            R = np.diag(np.broadcast_to(R, (n,))) if R.ndim <= 1 else \
                _square(R, "virtual_spring", n)
            if not np.all(np.isfinite(R)):
                raise ValueError("virtual_spring must be finite")
        self.virtual_spring = R
        self._exact_k = False    # K known to be exactly symmetric
        symmetric = exactly_symmetric(self.K)
        if not (symmetric or _is_symmetric(self.K)):
            raise ValueError("K must be symmetric (a stiffness matrix; "
                             "circulatory forces are not supported)")
        checked = False      # K + R known to be positive definite
        if target is None:
            scale = absmax(self.K)
            floor = 1e-12 * scale
            Ksym = self.K if symmetric else \
                (self.K + np.swapaxes(self.K, -1, -2)) / 2
            if not _exceeds(Ksym, floor):
                if not np.any(np.abs(_smallest_eigenvalue(Ksym)) <= floor):
                    raise ValueError(
                        "K must be positive semidefinite (a stiffness "
                        "matrix); it has a negative eigenvalue")
                raise ValueError(
                    "K is singular to working precision (an eigenvalue at "
                    "most 1e-12 of its largest entry): the system has "
                    "rigid-body modes, or stiffnesses over 1e12 apart "
                    "(rescale its coordinates); for rigid-body modes give "
                    "the final displacements as target= and a "
                    "virtual_spring= on the rigid coordinates (Eq. 16)")
            self.target = None
            # Without a virtual spring, K + R = K has just passed the same
            # test (one factorisation less per sample).
            checked = symmetric and not R.any()
            self._exact_k = symmetric
        else:
            self.target = y_target
        if not checked:
            _positive_definite(
                self.K + R if R.any() else self.K, "K + virtual_spring",
                " so that the residual energy vanishes only at the target; "
                "add a virtual_spring on the rigid-body coordinates")
        # Validated data: read-only, so that the system cannot change
        # behind the checks or behind the models cached from it (a new
        # system is built instead).
        for arr in (self.M, self.C, self.K, self.D, self.virtual_spring,
                    self.target):
            if arr is not None:
                arr.flags.writeable = False

    # Pickle and deepcopy restore arrays writeable: keep them read-only.
    __getstate__ = _validate.readonly_state
    __setstate__ = _validate.restore_readonly_state

    @property
    def ndof(self):
        """Number of degrees of freedom n (the state has 2n entries)."""
        return self.M.shape[-1]

    def to_ss(self, *, name=None):
        r"""State-space model with state :math:`[y, \dot y]` and outputs ``y``.

        Parameters
        ----------
        name : str, optional
            System name (default the MechanicalSystem's name).

        Returns
        -------
        control.StateSpace
            :math:`\dot x = A x + B u`, :math:`y = [I \ 0] x` with one input.

        Raises
        ------
        ValueError
            For a stack of systems (convert one at a time).
        """
        if self.batch_size is not None:
            raise ValueError("to_ss() needs a single system, not a stack")
        A, B = self._state_matrices()
        n = self.ndof
        Cout = np.hstack([np.eye(n), np.zeros((n, n))])
        kwargs = {}
        if name or self.name:
            kwargs["name"] = name or self.name
        return ct.ss(A, B[:, np.newaxis], Cout, np.zeros((n, 1)), **kwargs)

    def _stack(self):
        """Batch length (1 for a single system) for internal use."""
        return 1 if self.batch_size is None else self.batch_size

    def _state_matrices(self):
        """``A`` (..., 2n, 2n) and ``B`` (..., 2n) of ``x = [y, y']``."""
        lead = () if self.batch_size is None else (self.batch_size,)
        return state_matrices(self.M, self.C, self.K, self.D, lead)

    def energy_weight(self):
        r"""The weight ``Q = blockdiag(K + R, M)`` of the residual energy.

        Returns
        -------
        ndarray (2n, 2n) or (N, 2n, 2n)
            :math:`\tfrac12 x^T Q x` is the kinetic plus potential energy (with
            the virtual spring ``R``) of the state :math:`x = [y, \dot y]`.
        """
        lead = () if self.batch_size is None else (self.batch_size,)
        return energy_weight(self.M, self.K, self.virtual_spring, lead)

    def _target_displacements(self, target=None):
        """``y_f`` ((n,) or (N, n)) and whether it scales with the final
        input: `target` if given, else the plant's own or the unit-input
        equilibrium :math:`K^{-1} D`."""
        n = self.ndof
        if target is not None:
            return _batch_vector(target, "target", n), False
        if self.target is not None:
            return self.target, False
        if self.K.ndim == 2 and self.D.ndim == 1:
            return _solve_stack(self.K, self.D[:, np.newaxis])[:, 0], True
        lead = (self._stack(),)
        D = np.broadcast_to(self.D, lead + (n,))
        return _solve_stack(self.K, D[..., np.newaxis])[..., 0], True

    def __repr__(self):
        stack = f", stack of {self.batch_size}" if self.batch_size else ""
        return (f"MechanicalSystem(ndof={self.ndof}{stack}"
                + (f", name={self.name!r}" if self.name else "") + ")")


def residual_model(plant, *, Q=None, target=None, modes=None, zeta_max=None,
                   omega_band=None):
    r"""Matrices of the residual cost of a plant.

    The residual cost of a move is :math:`F = \sqrt{\tfrac12 e^T Q e}`, ``e =
    x(T_f) - x_f`` the state error about the target at the final time.

    * A :class:`MechanicalSystem` weighs ``e`` by its mechanical energy
      (kinetic + potential + virtual spring, the paper's Eqs. 15-16).
    * A state-space plant weighs, by default, the **modes that ring**:
      with :math:`A = V \operatorname{diag}(\lambda) V^{-1}` and
      :math:`w_k^H` the rows of :math:`V^{-1}`
      (:math:`w_k^H v_k = 1`), the error rings in the output as
      :math:`\sum_k 2 \operatorname{Re}(C v_k z_k e^{\lambda_k t})` with :math:`z_k =
      w_k^H e`, of
      amplitude :math:`a_k = 2 \|C v_k\| |z_k|` (the 2-norm over the
      outputs).  :math:`Q = \sum_k Q_k` over the selected modes, each ``Q_k``
      real symmetric positive semidefinite (rank 2 per output) with
      :math:`\tfrac12 e^T Q_k e = a_k^2 / 2`, so :math:`F = \sqrt{\sum_k a_k^2 / 2}`
      (see :func:`~control_shapers.modal_weight`).  For a step through a
      shaper :math:`\sum_i A_i e^{-s t_i}` ending at its last impulse
      ``t_n``, :math:`z_k = (c_k / \lambda_k) \sum_i A_i e^{\lambda_k (t_n - t_i)}`
      with :math:`c = V^{-1} B`: ``a_k`` is the unshaped step's amplitude times
      the classic residual vibration ratio ``V_k`` of the mode
      (:meth:`~control_shapers.Shaper.residual_vibration`).  The
      well-damped dynamics of a closed loop (its servo pair), which are
      the intended motion, do not count.

    Parameters
    ----------
    plant : MechanicalSystem, control.StateSpace or control.TransferFunction
        Continuous-time plant with one input.
    Q : None, 'output' or array_like, optional
        Weight of the state error for state-space plants.  None (default):
        the modal weight of the selected modes (above).  ``'output'``: the
        observability Gramian of the output, so that ``F**2`` is half the
        integrated squared output error of the free motion after the move
        (every mode counts; needs a stable plant).  An array: an n x n
        symmetric positive semidefinite weight that sees at least one
        oscillatory mode (:math:`v_k^H Q v_k > 0`), if the plant has any.
    target : array_like, optional
        The fixed target: the final state (n,) of a state-space plant, or
        the final displacements (ndof,) of a :class:`MechanicalSystem`
        (overriding its own).  Default: the plant's target, or the
        equilibrium :math:`-A^{-1} B` for a unit input scaled by the final
        input level.
    modes : int or sequence of int, optional
        Modal weight only: select the modes by index, in order of
        increasing undamped natural frequency (0 = the slowest), among
        all oscillatory pole pairs.  Excludes `zeta_max` and `omega_band`.
    zeta_max : float, optional
        Modal weight only: select the oscillatory modes with damping ratio
        ``<= zeta_max`` (in [0, 1]).  Default ``shapers.ring_zeta`` (0.3)
        when neither `modes` nor `omega_band` is given.
    omega_band : (float, float), optional
        Modal weight only: select the modes whose undamped natural
        frequency (rad/s) lies in ``[low, high]`` (with `zeta_max` too if
        given).

    Returns
    -------
    A, B, Q, x_f : ndarray
        ``A`` (n, n), ``B`` (n,), ``Q`` (n, n) and ``x_f`` (n,).
    scaled : bool
        True if ``x_f`` is the unit-input equilibrium (to be scaled by the
        final input level), False if it is a fixed target.

    Raises
    ------
    ValueError
        If no mode is selected (the message says how to pass ``Q=`` or
        choose modes), a selected mode is unstable, or a weight is not
        symmetric positive semidefinite or sees no oscillatory mode.
    control.ControlArgument
        For mode-selection keywords with a :class:`MechanicalSystem` or an
        explicit `Q`.

    Examples
    --------
    A servo pair (wn 2 rad/s, zeta 0.6) and a flexible mode (wn 20 rad/s,
    zeta 0.02): the default weight measures the flexible mode only, so a
    ZV on it leaves no residual.

    >>> import control as ct
    >>> import control_shapers as cs
    >>> sys = ct.tf([4], [1, 2.4, 4]) * ct.tf([400], [1, 0.8, 400])
    >>> A, B, Q, x_f, scaled = cs.residual_model(sys)
    >>> Q.shape, scaled
    ((4, 4), True)
    >>> bool(cs.residual_energy(sys, cs.ZV(20.0, 0.02)) < 1e-8)
    True
    >>> bool(cs.residual_energy(sys, cs.ZV(20.0, 0.02), Q='output') > 0.1)
    True
    """
    selection = (modes, zeta_max, omega_band)
    if isinstance(plant, MechanicalSystem):
        _mechanical_options(Q, selection)
        A, B = plant._state_matrices()
        y_f, scaled = plant._target_displacements(target)
        y_f = np.broadcast_to(y_f, A.shape[:-2] + (plant.ndof,))
        x_f = np.concatenate([y_f, np.zeros_like(y_f)], axis=-1)
        return A, B, plant.energy_weight(), x_f, scaled
    sys = _validate.statespace(plant, "plant")
    if not sys.isctime():
        raise ValueError("plant must be a continuous-time system")
    if sys.ninputs != 1:
        raise ct.ControlDimension(
            f"plant must have one input, got {sys.ninputs}; select one with "
            "sys[:, j] or build a MechanicalSystem")
    A = np.asarray(sys.A, dtype=float)
    B = np.asarray(sys.B, dtype=float)[:, 0]
    n = A.shape[0]
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ValueError("plant must have finite A and B")
    stable = np.all(np.linalg.eigvals(A).real < 0) if n else True
    Cout = np.asarray(sys.C, dtype=float)
    Q = modal._state_space_weight(A, Cout, Q, stable, selection, B=B)
    if target is None:
        if not stable and np.linalg.matrix_rank(A) < n:
            raise ValueError("A is singular (a pole at the origin): give the "
                             "final state as target=")
        x_f = np.linalg.solve(A, -B)
        scaled = True
    else:
        x_f = np.asarray(target, dtype=float).reshape(-1)
        if x_f.size != n:
            raise ct.ControlDimension(f"target must have {n} entries")
        scaled = False
    return A, B, Q, x_f, scaled


def _residual_blocks(plant, *, Q=None, target=None, modes=None,
                     zeta_max=None, omega_band=None):
    """:func:`residual_model` as :class:`~control_shapers.plants._models.ResidualModels`
    with a sample axis: a :class:`MechanicalSystem` keeps its blocks (its
    ``A`` and ``Q`` are formed only if asked for)."""
    if not isinstance(plant, MechanicalSystem):
        return state_models(*residual_model(
            plant, Q=Q, target=target, modes=modes, zeta_max=zeta_max,
            omega_band=omega_band))
    _mechanical_options(Q, (modes, zeta_max, omega_band))
    if target is None and plant.target is None:
        # The equilibrium K^-1 D follows later (from the engine's modes).
        y_f, scaled = None, True
    else:
        y_f, scaled = plant._target_displacements(target)
    return mechanical_models(plant.M, plant.C, plant.K, plant.D,
                             plant.virtual_spring, y_f, scaled,
                             plant.batch_size, exact=plant._exact_k)


def _mechanical_options(Q, selection):
    if Q is not None or any(s is not None for s in selection):
        raise ct.ControlArgument(
            "Q and the mode selection (modes=, zeta_max=, omega_band=) "
            "are for state-space plants; a MechanicalSystem's weight is "
            "its energy")

