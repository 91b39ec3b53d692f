"""The uncertain plant: a builder over a box of parameters (Eq. 14).

:class:`UncertainPlant` maps uncertain parameters to plants (a
:class:`~control_shapers.MechanicalSystem` or a python-control model),
provides grids and samples of the box and the Gaussian weighting of
Eq. 17 (:class:`Gaussian`), and builds the residual-cost matrices of its
samples through :class:`~control_shapers.plants._building.ModelBuilder` (batch
probe, per-point cache).  Public through :mod:`control_shapers.plants.mechanical`.
"""

import copy
import numbers
from types import MappingProxyType

import control as ct
import numpy as np
from scipy.stats import qmc

from .. import _validate, config
from . import modes as modal
from ._building import ModelBuilder
from .mechanical import MechanicalSystem, _residual_blocks

__all__ = ["UncertainPlant", "Gaussian"]


def _frozen(values):
    """A read-only float copy."""
    arr = np.array(values, dtype=float)
    arr.flags.writeable = False
    return arr


def _frozen_matrix(value, name):
    """A read-only float copy of a matrix or vector argument."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of real numbers, got "
                        f"{type(value).__name__}") from None
    arr.flags.writeable = False
    return arr


class Gaussian:
    r"""Gaussian weighting of the uncertain parameters (paper Eq. 17).

    The residual energy at parameters ``p`` is weighted by
    :math:`w(p) = e^{-(p - p_\mathrm{nom})^T \Gamma^{-1}
    (p - p_\mathrm{nom})}` exactly as printed
    in Eq. 17 (no factor 1/2: it is the density of a normal distribution
    with covariance ``Gamma / 2``, up to scale).

    Parameters
    ----------
    covariance : float or array_like
        ``Gamma``: a variance (one parameter), per-parameter variances, or
        a symmetric positive definite matrix, in the parameters' units
        squared.
    mean : dict, optional
        ``p_nom``; defaults to the nominal parameters of the plant.

    Notes
    -----
    A Gaussian is immutable: it keeps copies of `covariance` (a read-only
    array) and `mean` (shown as a read-only mapping of floats), so that
    changing the arguments afterwards changes neither it nor the plants
    that use it.

    Examples
    --------
    >>> import control_shapers as cs
    >>> mean = {"k": 1.0}
    >>> weight = cs.Gaussian(0.01, mean=mean)
    >>> mean["k"] = 2.0
    >>> weight.mean["k"], weight.covariance.flags.writeable
    (1.0, False)
    """

    def __init__(self, covariance, mean=None):
        cov = _validate.real_array(covariance, "covariance", finite=True)
        if cov.size == 0:
            raise ValueError("covariance must not be empty")
        if mean is not None and not isinstance(mean, dict):
            raise TypeError("mean must be None or a dict keyed by parameter "
                            f"name, got {type(mean).__name__}")
        cov = np.array(cov)
        cov.setflags(write=False)
        self._covariance = cov
        self._mean = None if mean is None else {
            key: _validate.real_scalar(value, f"mean[{key!r}]")
            for key, value in mean.items()}

    @property
    def covariance(self):
        """``Gamma`` as given (read-only array)."""
        return self._covariance

    @property
    def mean(self):
        """``p_nom`` (read-only mapping of floats), or None."""
        return None if self._mean is None else MappingProxyType(self._mean)

    # Pickle and deepcopy restore arrays writeable: keep them read-only.
    __getstate__ = _validate.readonly_state
    __setstate__ = _validate.restore_readonly_state

    def _matrix(self, nparams):
        cov = self.covariance
        if cov.ndim <= 1:
            if cov.size not in (1, nparams):
                raise ct.ControlDimension(
                    f"covariance must be one variance, {nparams} variances "
                    f"or a {nparams}x{nparams} matrix, got shape "
                    f"{cov.shape}")
            cov = np.diag(np.broadcast_to(cov, (nparams,)).astype(float))
        if cov.shape != (nparams, nparams):
            raise ct.ControlDimension(
                f"covariance must be {nparams}x{nparams}, got {cov.shape}")
        if not np.allclose(cov, cov.T) or np.any(np.linalg.eigvalsh(cov) <= 0):
            raise ValueError("covariance must be symmetric positive definite")
        return cov

    def __repr__(self):
        return f"Gaussian(covariance={self.covariance.tolist()!r})"


# Default design grids of many parameters are capped near this many points
# (41 per axis up to three parameters); any grid above _GRID_MAX points is
# refused before it is allocated.
_DEFAULT_GRID_TOTAL = 1e5
_GRID_MAX = 1 << 24


class UncertainPlant:
    """A plant whose parameters lie in a box (paper Eq. 14).

    Parameters
    ----------
    build : callable
        ``build(**params)`` returns the plant at the given parameter
        values: a :class:`MechanicalSystem`, a ``control.StateSpace`` or a
        SISO ``control.TransferFunction`` (continuous time, one input).
    bounds : dict
        Maps each uncertain parameter name to ``(lower, upper)``.
    nominal : dict, optional
        Nominal value of each parameter (default: the middle of its
        bounds).  Must lie inside the bounds.
    distribution : None, 'uniform' or Gaussian, optional
        Weighting of the uncertain box: uniform (default) or the Gaussian
        weighting of Eq. 17.
    Q : None, 'output' or array_like, optional
        Residual weight for state-space plants (see :func:`residual_model`):
        by default the modal weight of the modes that ring.
    target : array_like, optional
        Fixed target of every built plant (see :func:`residual_model`):
        final state of a state-space plant, needed for plants with
        rigid-body modes, or final displacements of a
        :class:`MechanicalSystem`.
    vectorized : bool
        If True, `build` is called once with every parameter as an array
        of N samples and must return a :class:`MechanicalSystem` holding
        the N systems as stacked matrices (for one degree of freedom, 1-D
        arrays of N values).  Without it, a builder that happens to
        accept arrays is used the same way after a probe: one call with
        arrays, checked against per-sample calls at a few samples (see
        :attr:`batch_build`); a builder that needs scalars is called once
        per new parameter point.
    modes, zeta_max, omega_band : optional
        Which modes the default residual of a state-space plant measures:
        by index, by damping ratio at most `zeta_max` (default
        ``shapers.ring_zeta``, read when the plant is made) or by band of
        undamped natural frequency (rad/s); see :func:`residual_model`.

    Notes
    -----
    The plant is immutable: its built models are cached (per parameter
    point, and for the last few parameter sets), so an attribute change
    would silently keep the old plants.  Make changed copies with
    :meth:`with_target`, :meth:`with_Q`, :meth:`with_nominal`,
    :meth:`with_bounds` and :meth:`with_distribution`.
    :attr:`build_calls` counts the calls of `build`.

    Examples
    --------
    The paper's Example A, stiffness uncertain in [0.7, 1.3]:

    >>> import control_shapers as cs
    >>> plant = cs.UncertainPlant(
    ...     lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {'k': (0.7, 1.3)},
    ...     nominal={'k': 1.0})
    >>> plant.grid(3)
    array([[0.7],
           [1. ],
           [1.3]])
    """

    def __init__(self, build, bounds, nominal=None, *, distribution=None,
                 Q=None, target=None, vectorized=False, modes=None,
                 zeta_max=None, omega_band=None):
        if not callable(build):
            raise TypeError("build must be callable: build(**params) -> plant")
        if not isinstance(bounds, dict) or not bounds:
            raise TypeError("bounds must be a non-empty dict "
                            "{name: (lower, upper)}")
        names, lower, upper = [], [], []
        for key, pair in bounds.items():
            try:
                lo, hi = pair
            except (TypeError, ValueError):
                raise ValueError(f"bounds[{key!r}] must be a pair "
                                 "(lower, upper) of numbers") from None
            # Types here (numpy reads True as 1.0); finiteness and order
            # below.
            lo, hi = (_validate.real_array(v, f"bounds[{key!r}]") for v in (lo, hi))
            if lo.ndim or hi.ndim:
                raise ValueError(f"bounds[{key!r}] must be a pair (lower, "
                                 "upper) of numbers")
            lo, hi = float(lo), float(hi)
            if not (np.isfinite(lo) and np.isfinite(hi)) or lo >= hi:
                raise ValueError(f"bounds[{key!r}] must be finite with "
                                 f"lower < upper, got ({lo}, {hi})")
            names.append(str(key))
            lower.append(lo)
            upper.append(hi)
        self._build = build
        self._names = tuple(names)
        self._lower = _frozen(lower)
        self._upper = _frozen(upper)
        if nominal is None:
            self._nominal = _frozen((self._lower + self._upper) / 2)
        else:
            if not isinstance(nominal, dict):
                raise TypeError("nominal must be None or a dict keyed by "
                                f"parameter name, got {type(nominal).__name__}")
            if set(nominal) != set(names):
                raise ValueError(f"nominal must give exactly the parameters "
                                 f"{names}, got {sorted(nominal)}")
            self._nominal = _frozen([
                _validate.real_scalar(nominal[k], f"nominal[{k!r}]")
                for k in names])
            for k, v, lo, hi in zip(names, self._nominal, lower, upper):
                if not lo <= v <= hi:
                    raise ValueError(f"nominal[{k!r}]={v} is outside its "
                                     f"bounds [{lo}, {hi}]")
        self._set_distribution(distribution)
        # As given (with_target passes them on), then checked and resolved.
        # Copies: a list or array changed by the caller afterwards must
        # not reach the with_* copies of this plant.
        self._user_selection = copy.deepcopy(
            {"modes": modes, "zeta_max": zeta_max, "omega_band": omega_band})
        selection = modal._weight_options(Q, vectorized, modes, zeta_max,
                                          omega_band)
        self._selected, (self._modes, self._zeta_max, self._omega_band) = \
            selection
        # 'output' (a name) or a weight matrix.
        self._Q = Q if Q is None or isinstance(Q, str) else \
            _frozen_matrix(Q, "Q")
        self._target = None if target is None else \
            _frozen_matrix(target, "target")
        self._vectorized = bool(vectorized)
        self._model_cache = {}
        self._builder = ModelBuilder(build, self._names, self._model,
                                     MechanicalSystem, self._vectorized)

    def _set_distribution(self, distribution):
        """Validate and keep the weighting of the box (Eq. 17)."""
        if distribution is None or (isinstance(distribution, str)
                                    and distribution == "uniform"):
            self._distribution = None
            return
        if not isinstance(distribution, Gaussian):
            raise TypeError("distribution must be None, 'uniform' or a "
                            "control_shapers.Gaussian")
        self._distribution = distribution
        self._cov_inv = _frozen(np.linalg.inv(
            distribution._matrix(self.nparams)))
        if distribution.mean is None:
            self._mean = self._nominal
            return
        self._mean = _frozen(self._point(distribution.mean,
                                         "distribution.mean"))
        outside = (self._mean < self._lower) | (self._mean > self._upper)
        if np.any(outside):
            raise ValueError(
                "distribution.mean must lie inside the bounds, got "
                f"{dict(zip(self._names, self._mean.tolist()))}")

    # Pickle and deepcopy restore arrays writeable: keep them read-only.
    __getstate__ = _validate.readonly_state
    __setstate__ = _validate.restore_readonly_state

    def __setattr__(self, name, value):
        # Immutable: the built models are cached, so a changed attribute
        # would silently keep the old plants.  (Other attributes, such as
        # annotations of the modes a plant was made from, may be added.)
        if isinstance(getattr(type(self), name, None), property):
            raise AttributeError(
                f"UncertainPlant is immutable (its built models are cached); "
                f"make a changed copy with the with_* methods (with_target, "
                f"with_Q, with_nominal, with_bounds, with_distribution) "
                f"instead of setting {name!r}")
        object.__setattr__(self, name, value)

    # -- read-only attributes ------------------------------------------------
    @property
    def build(self):
        r"""The builder ``build(**params) -> plant`` (read-only)."""
        return self._build

    @property
    def names(self):
        """Names of the uncertain parameters (tuple of str)."""
        return self._names

    @property
    def lower(self):
        """Lower bound of each parameter (read-only array)."""
        return self._lower

    @property
    def upper(self):
        """Upper bound of each parameter (read-only array)."""
        return self._upper

    @property
    def nominal(self):
        """Nominal parameters (read-only array)."""
        return self._nominal

    @property
    def distribution(self):
        """None (uniform weighting) or the Gaussian of Eq. 17."""
        return self._distribution

    @property
    def Q(self):
        """Residual weight of state-space plants, or None (read-only)."""
        return self._Q

    @property
    def target(self):
        """Fixed target of every built plant, or None (read-only)."""
        return self._target

    @property
    def vectorized(self):
        """Whether `build` is declared to take arrays."""
        return self._vectorized

    @property
    def mode_selection(self):
        """The modes the default modal weight of state-space plants
        measures: a dict of the resolved ``modes``, ``zeta_max`` and
        ``omega_band`` (see :func:`residual_model`; read-only)."""
        return {"modes": self._modes, "zeta_max": self._zeta_max,
                "omega_band": self._omega_band}

    @property
    def build_calls(self):
        """Number of calls of `build` so far (a batch call counts once).

        A plain builder that also accepts arrays is called once per batch
        after a probe; one that does not is called once per new parameter
        point (points are cached per plant).
        """
        return self._builder.calls

    @property
    def batch_build(self):
        """Whether batches are built by one call of `build`: True for a
        vectorized builder or a plain one that passed the probe, False if
        the probe failed, None before the first batch."""
        return self._builder.batch

    def _model(self, plant):
        """:func:`residual_model` of one built plant with this plant's
        weight, target and mode selection (the default selection applies
        to state-space plants only)."""
        if isinstance(plant, MechanicalSystem) and not self._selected:
            return _residual_blocks(plant, Q=self._Q, target=self._target)
        return _residual_blocks(plant, Q=self._Q, target=self._target,
                                modes=self._modes, zeta_max=self._zeta_max,
                                omega_band=self._omega_band)

    # -- parameters --------------------------------------------------------
    @property
    def nparams(self):
        """Number of uncertain parameters."""
        return len(self.names)

    def _point(self, values, argname):
        if isinstance(values, (dict, MappingProxyType)):
            if set(values) != set(self.names):
                raise ValueError(f"{argname} must give the parameters "
                                 f"{list(self.names)}")
            return np.array([_validate.real_scalar(values[k],
                                                   f"{argname}[{k!r}]")
                             for k in self.names])
        arr = _validate.real_array(values, argname).reshape(-1)
        if arr.size != self.nparams:
            raise ct.ControlDimension(f"{argname} must have {self.nparams} "
                                      "entries")
        return arr

    def as_params(self, params):
        """Parameter samples as an (N, nparams) array.

        Parameters
        ----------
        params : array_like, dict or None
            An (N, nparams) or (N,) array (one parameter), a dict of
            equal-length arrays keyed by parameter name, or None for the
            nominal parameters.

        Returns
        -------
        ndarray (N, nparams)
            The samples, one row each, columns in the order of ``names``.
        """
        if params is None:
            return self.nominal[np.newaxis, :]
        if isinstance(params, (bool, np.bool_)):
            raise TypeError("params must be an array of real numbers or a "
                            "dict, got bool")
        if isinstance(params, dict):
            if set(params) != set(self.names):
                raise ValueError(f"params must give the parameters "
                                 f"{list(self.names)}, got {sorted(params)}")
            cols = [_validate.real_array(params[k], f"params[{k!r}]").reshape(-1)
                    for k in self.names]
            sizes = {k: c.size for k, c in zip(self.names, cols)}
            if len(set(sizes.values()) - {1}) > 1:
                raise ct.ControlDimension(
                    f"params must give arrays of one length (or single "
                    f"values), got lengths {sizes}")
            arr = np.stack(np.broadcast_arrays(*cols), axis=-1)
        else:
            arr = _validate.real_array(params, "params")
            if arr.ndim <= 1:
                arr = arr.reshape(-1, 1) if self.nparams == 1 else \
                    arr.reshape(1, -1)
        if arr.ndim != 2 or arr.shape[1] != self.nparams:
            raise ct.ControlDimension(
                f"params must have shape (N, {self.nparams}), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError("params must be finite")
        if arr.shape[0] == 0:
            raise ValueError("params must have at least one sample, got "
                             f"shape {arr.shape}")
        return arr

    def grid(self, num=None):
        """Uniform grid of the box, shape (N, nparams).

        Parameters
        ----------
        num : int or sequence of int, optional
            Points per parameter; several parameters give the tensor
            grid.  One point holds that parameter at its nominal value.
            Default ``shapers.grid`` (41) per parameter, reduced for four
            or more parameters so that the grid has at most about 10^5
            points (17 per axis for four parameters, 10 for five, 6 for
            six).

        Returns
        -------
        ndarray (N, nparams)
            The grid points, the last parameter varying fastest.

        Raises
        ------
        ValueError
            For a grid of more than 2^24 (about 1.7e7) points, before
            allocating it: use fewer points per parameter, or
            :meth:`samples` (Sobol points cover many parameters better).
        """
        default = num is None
        num = config._get("grid", num)
        if isinstance(num, numbers.Integral) and not isinstance(num, bool):
            nums = [num] * self.nparams
        elif np.ndim(num) == 1 and not isinstance(num, (str, bytes)):
            nums = list(num)
        else:
            raise TypeError(f"num must be an integer count of points per "
                            f"parameter, or one count per parameter, got "
                            f"{num!r}")
        if len(nums) != self.nparams:
            raise ValueError(f"num must give {self.nparams} counts, got "
                             f"{len(nums)}")
        # One point on an axis means that parameter is held at its nominal.
        nums = [_validate.count(n, "num", minimum=1) for n in nums]
        if default:
            nums = [min(n, c) for n, c in zip(
                nums, self._default_counts(max(nums)))] \
                if self.nparams > 1 else nums
        total = int(np.prod([float(n) for n in nums]))
        if total > _GRID_MAX:
            raise ValueError(
                f"a grid of {' x '.join(map(str, nums))} = {total:.3g} points "
                f"would need about {total * self.nparams * 8 / 2**30:.2g} GB "
                f"for the points alone (limit {_GRID_MAX:.3g} points): give "
                "fewer points per parameter (num=...), or use Sobol samples "
                "(plant.samples(n)) for many parameters")
        axes = [np.linspace(lo, hi, n) if n > 1 else np.array([nom])
                for lo, hi, n, nom in zip(self.lower, self.upper, nums,
                                          self.nominal)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=-1)

    def _default_counts(self, num):
        """Points per parameter of a default grid of `num` per axis: at
        most about ``_DEFAULT_GRID_TOTAL`` points in all."""
        if isinstance(num, (bool, np.bool_)) or not isinstance(
                num, numbers.Integral) or self.nparams == 1:
            return num        # validated by the caller
        cap = int(np.floor(_DEFAULT_GRID_TOTAL ** (1.0 / self.nparams)
                           + 1e-9))
        return [min(int(num), max(cap, 2))] * self.nparams

    def samples(self, num, *, method="sobol", seed=None):
        """Samples of the box, shape (num, nparams).

        Parameters
        ----------
        num : int
            Number of samples.
        method : {'sobol', 'halton', 'random', 'gaussian'}
            Scrambled low-discrepancy sequences, uniform random samples, or
            draws from the Gaussian weighting (normal with covariance
            ``Gamma / 2``, see :class:`Gaussian`) truncated to the box.
        seed : int or numpy.random.Generator, optional
            Seed for reproducible samples.

        Returns
        -------
        ndarray (num, nparams)
            The samples, inside the box.
        """
        n = _validate.count(num, "num", minimum=1)
        if seed is not None and not isinstance(
                seed, (np.random.Generator, np.random.SeedSequence)):
            seed = _validate.count(seed, "seed", minimum=0)
        rng = np.random.default_rng(seed)
        d = self.nparams
        if method == "sobol":
            unit = qmc.Sobol(d, scramble=True, seed=rng).random(n)
        elif method == "halton":
            unit = qmc.Halton(d, scramble=True, seed=rng).random(n)
        elif method == "random":
            unit = rng.random((n, d))
        elif method == "gaussian":
            if self.distribution is None:
                raise ValueError("method='gaussian' needs a Gaussian "
                                 "distribution on the plant")
            cov = np.linalg.inv(self._cov_inv) / 2
            out = np.empty((0, d))
            drawn = 0
            while out.shape[0] < n:
                draw = rng.multivariate_normal(self._mean, cov, size=2 * n)
                drawn += 2 * n
                inside = np.all((draw >= self.lower) & (draw <= self.upper),
                                axis=1)
                out = np.concatenate([out, draw[inside]])
                if out.shape[0] < n and drawn >= 1000 * n:
                    raise ValueError(
                        "the Gaussian distribution puts almost no mass "
                        f"inside the bounds ({out.shape[0]} of {drawn} "
                        "draws): widen the bounds or the covariance")
            return out[:n]
        else:
            raise ValueError("method must be 'sobol', 'halton', 'random' or "
                             f"'gaussian', got {method!r}")
        return qmc.scale(unit, self.lower, self.upper)

    def weights(self, params):
        r"""Weight of each sample: 1 (uniform) or Eq. 17's Gaussian weight.

        Parameters
        ----------
        params : array_like or dict
            Parameter samples (see :meth:`as_params`).

        Returns
        -------
        ndarray (N,)
            :math:`w(p) = e^{-(p - p0)^T \Gamma^{-1} (p - p0)}`, or ones.
        """
        params = self.as_params(params)
        if self.distribution is None:
            return np.ones(params.shape[0])
        d = params - self._mean
        return np.exp(-np.einsum("ni,ij,nj->n", d, self._cov_inv, d))

    # -- plants ------------------------------------------------------------
    def plant(self, params=None):
        """The plant at one parameter point.

        Parameters
        ----------
        params : dict or sequence of float, optional
            The point (default the nominal parameters).

        Returns
        -------
        MechanicalSystem or control.StateSpace
            What `build` returns there.
        """
        p = self.nominal if params is None else self._point(params, "params")
        return self._builder._call(dict(zip(self.names, p.tolist())))

    def _replace(self, *, share_models, **changes):
        args = dict(bounds=dict(zip(self._names, zip(self._lower.tolist(),
                                                     self._upper.tolist()))),
                    nominal=dict(zip(self._names, self._nominal.tolist())),
                    distribution=self._distribution, Q=self._Q,
                    target=self._target, vectorized=self._vectorized,
                    **self._user_selection)
        if "Q" in changes:
            # A new weight replaces the mode selection of the old one.
            args.update(modes=None, zeta_max=None, omega_band=None)
        args.update(changes)
        new = UncertainPlant(self._build, args.pop("bounds"),
                             args.pop("nominal"), **args)
        if share_models and new._names == self._names:
            # The built models depend on build, Q, target and the selection.
            new._builder = self._builder
        return new

    def with_target(self, target):
        """The same uncertain plant with another fixed target.

        Parameters
        ----------
        target : array_like or None
            The fixed terminal state or displacements (see
            :func:`residual_model`); None restores the unit-input
            equilibrium.

        Returns
        -------
        UncertainPlant
            Same builder, box, nominal, distribution and weight.
        """
        return self._replace(share_models=False, target=target)

    def with_Q(self, Q):
        """The same uncertain plant with another residual weight.

        Parameters
        ----------
        Q : None, 'output' or array_like
            Residual weight of state-space plants (see
            :func:`residual_model`).

        Returns
        -------
        UncertainPlant
            Same builder, box, nominal, distribution and target.
        """
        return self._replace(share_models=False, Q=Q)

    def with_nominal(self, nominal):
        """The same uncertain plant with other nominal parameters.

        Parameters
        ----------
        nominal : dict
            Nominal value of each parameter, inside the bounds.

        Returns
        -------
        UncertainPlant
            Same builder and box; the built models are shared.
        """
        return self._replace(share_models=True, nominal=nominal)

    def with_bounds(self, bounds, nominal=None):
        """The same builder on another box.

        Parameters
        ----------
        bounds : dict
            Maps each parameter name to ``(lower, upper)``.
        nominal : dict, optional
            Nominal parameters (default: the middle of the new box).

        Returns
        -------
        UncertainPlant
            Same builder, distribution, weight and target; the built
            models are shared when the parameter names agree.
        """
        return self._replace(share_models=True, bounds=bounds,
                             nominal=nominal)

    def with_distribution(self, distribution):
        """The same uncertain plant with another weighting.

        Parameters
        ----------
        distribution : None, 'uniform' or Gaussian
            Weighting of the uncertain box.

        Returns
        -------
        UncertainPlant
            Same builder and box; the built models are shared.
        """
        return self._replace(share_models=True, distribution=distribution)

    def residual_models(self, params, *, cache=True):
        """Stacked residual-cost matrices at every sample (see
        :func:`residual_model`): ``A`` (N, n, n), ``B`` (N, n), ``Q``
        (N, n, n), ``x_f`` (N, n) and the `scaled` flag (read-only
        arrays).

        The result reads as that tuple (unpacking, indexing).  For a
        builder of :class:`MechanicalSystem` it holds the blocks ``M, C,
        K, D`` and forms ``A`` and ``Q`` only when they are read: the
        residual engine works from the blocks.

        The plant does not change between calls, so built models are
        cached: the last few parameter sets, and each parameter point of
        batches up to a few thousand samples, so that an optimizer, its
        refinement points and its worst-case checks build every point
        once.

        Parameters
        ----------
        params : array_like or dict
            Parameter samples (see :meth:`as_params`).
        cache : bool
            False builds without keeping the result (for samples used
            once, such as Monte Carlo chunks).

        Returns
        -------
        sequence
            ``(A, B, Q, x_f, scaled)``, read as a tuple.
        """
        params = self.as_params(params)
        if not cache:
            return self._build_models(params, cache=False)
        key = params.tobytes()
        cached = self._model_cache.get(key)
        if cached is None:
            cached = self._build_models(params)
            # Single points (a 1-D search) go to the per-point cache only,
            # so that they do not push the design grids out.
            if params.shape[0] > 1:
                if len(self._model_cache) >= 8:
                    _drop_oldest(self._model_cache)
                self._model_cache[key] = cached
        return cached

    def _build_models(self, params, cache=True):
        return self._builder.models(params, cache=cache).freeze()

    def __repr__(self):
        box = ", ".join(f"{k} in [{lo:g}, {hi:g}]"
                        for k, lo, hi in zip(self.names, self.lower,
                                             self.upper))
        return f"UncertainPlant({box})"


def _drop_oldest(cache):
    """Remove the oldest entry of a dict cache; tolerant of threads that
    share the plant (another may have removed it first)."""
    try:
        cache.pop(next(iter(cache)), None)
    except (StopIteration, RuntimeError):
        pass
