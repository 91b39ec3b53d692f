"""Commands affine in design variables: the variables of the minimax and
bang-bang designers.

A :class:`StepParameterization` maps design variables ``x`` to a step
sequence ``u = sum_i A_i H(t - T_i)`` whose amplitudes and times are
affine in ``x``, with linear constraints and bounds; the epigraph solve
(:mod:`control_shapers.design._epigraph`) designs any of them with the
closed-form gradients of :mod:`control_shapers.residual.engine`.
"""

import control as ct
import numpy as np

from .. import _validate

__all__ = ["StepParameterization"]


def _matrix(value, name, shape=None):
    """A finite 2-D float array (of `shape`, if given)."""
    arr = _validate.real_array(value, name, finite=True)
    if arr.ndim != 2:
        raise ct.ControlDimension(f"{name} must be a 2-D array (steps x "
                                  f"variables), got shape {arr.shape}")
    if shape is not None and arr.shape != shape:
        raise ct.ControlDimension(f"{name} must have shape {shape} (as "
                                  f"amp_matrix), got {arr.shape}")
    return arr


def _vector(value, name, n):
    arr = _validate.real_array(value, name, finite=True).reshape(-1)
    if arr.size != n:
        raise ct.ControlDimension(f"{name} must have {n} entries (one per "
                                  f"step), got {arr.size}")
    return arr


def _bounds(bounds, m):
    try:
        pairs = [tuple(b) for b in bounds]
    except TypeError:
        raise TypeError("bounds must be a sequence of (lower, upper) "
                        "pairs") from None
    if len(pairs) != m or any(len(b) != 2 for b in pairs):
        raise ct.ControlDimension(f"bounds must give one (lower, upper) "
                                  f"pair per variable ({m}), got "
                                  f"{len(pairs)}")
    return pairs


def _linear(pair, name, m):
    """Linear constraints ``(matrix (r, m), offset (r,))``."""
    if pair is None:
        return np.zeros((0, m)), np.zeros(0)
    try:
        matrix, offset = pair
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a pair (matrix, offset)") from None
    matrix = np.asarray(matrix, dtype=float).reshape(-1, m) if np.size(
        matrix) % m == 0 and np.ndim(matrix) == 2 else None
    if matrix is None:
        raise ct.ControlDimension(f"{name} matrix must have {m} columns "
                                  f"(one per variable)")
    offset = _vector(offset, f"{name} offset", matrix.shape[0])
    return matrix, offset


class StepParameterization:
    r"""A command :math:`u = \sum_i A_i H(t - T_i)` affine in design
    variables.

    ``amplitudes = amp_matrix @ x + amp_offset`` and ``times =
    time_matrix @ x + time_offset``; the last time is the final time.
    Linear constraints ``ineq_matrix @ x >= ineq_offset`` and
    ``eq_matrix @ x == eq_offset`` and simple `bounds` complete it.

    Parameters
    ----------
    amp_matrix, amp_offset, time_matrix, time_offset : array_like
        The affine maps (k x m and k,); shapes that do not match raise
        ``control.ControlDimension``.
    bounds : sequence of (lower, upper)
        Bounds on each of the m variables (None for unbounded).
    ineq : tuple (matrix, offset), optional
        Linear inequalities ``matrix @ x >= offset`` (default none).
    eq : tuple (matrix, offset), optional
        Linear equalities ``matrix @ x == offset`` (default none).

    Examples
    --------
    Two impulses ``[x_0, 1 - x_0]`` at times ``[0, x_1]``:

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> param = cs.StepParameterization(
    ...     [[1, 0], [-1, 0]], [0, 1], [[0, 0], [0, 1]], [0, 0],
    ...     [(0, 1), (0, None)])
    >>> param.steps(np.array([0.5, 3.0]))
    (array([0.5, 0.5]), array([0., 3.]))
    """

    def __init__(self, amp_matrix, amp_offset, time_matrix, time_offset,
                 bounds, ineq=None, eq=None):
        self.amp_matrix = _matrix(amp_matrix, "amp_matrix")
        k, m = self.amp_matrix.shape
        self.amp_offset = _vector(amp_offset, "amp_offset", k)
        self.time_matrix = _matrix(time_matrix, "time_matrix", (k, m))
        self.time_offset = _vector(time_offset, "time_offset", k)
        self.bounds = _bounds(bounds, m)
        self.ineq = _linear(ineq, "ineq", m)
        self.eq = _linear(eq, "eq", m)

    @property
    def nvars(self):
        """Number of design variables m."""
        return self.amp_matrix.shape[1]

    def steps(self, x):
        """Step amplitudes and times for design variables `x`.

        Parameters
        ----------
        x : ndarray (m,)
            Design variables.

        Returns
        -------
        amplitudes, times : ndarray (k,)
            The step sequence (times in seconds).
        """
        return (self.amp_matrix @ x + self.amp_offset,
                self.time_matrix @ x + self.time_offset)

    def energy_squared(self, engine, x, gradient=False):
        """Squared residual energy ``F**2`` at every sample of `engine`.

        Parameters
        ----------
        engine : ResidualEngine
            The plant samples.
        x : ndarray (m,)
            Design variables.
        gradient : bool
            Also return the gradient with respect to `x`.

        Returns
        -------
        J : ndarray (N,)
            ``F**2`` (:meth:`ResidualEngine.energy_squared`).
        dJ_dx : ndarray (N, m)
            With `gradient`: its gradient with respect to `x`.
        """
        amps, times = self.steps(x)
        # Iterates may have unordered times (negative delays): the
        # engine's unchecked entry, smooth through them.
        steps = engine._steps(amps, times, None, ordered=False)
        if not gradient:
            return engine._energy_squared(steps, False)
        J, dJa, dJt = engine._energy_squared(steps, True)
        return J, dJa @ self.amp_matrix + dJt @ self.time_matrix

    def error(self, engine, x):
        """State error at every sample and its Jacobian.

        Parameters
        ----------
        engine : ResidualEngine
            The plant samples.
        x : ndarray (m,)
            Design variables.

        Returns
        -------
        e : ndarray (N, n)
            State error ``x(T_f) - x_f``.
        de_dx : ndarray (N, n, m)
            Its Jacobian with respect to `x`.
        """
        amps, times = self.steps(x)
        e, dea, det = engine._error(
            engine._steps(amps, times, None, ordered=False), True)
        return e, dea @ self.amp_matrix + det @ self.time_matrix
