"""Residual energy or vibration of designs across the uncertain box.

:func:`residual_response` evaluates designs (shapers, bang-bang profiles,
design results) over the parameter samples of an
:class:`~control_shapers.UncertainPlant` and returns a
:class:`ResidualResponse`, whose :meth:`~ResidualResponse.plot` draws it
with :func:`~control_shapers.residual_response_plot` (the python-control
response/plot pattern).
"""

import numpy as np

from .. import _validate
from ..plants.uncertain import UncertainPlant
from ..shapers.shaper import _as_steps
from ..shapers.smoother import Smoother
from ._equal import same_fields
from .energy import mode_residual_vibration
from .engine import ResidualEngine, _command_energy

__all__ = ["residual_response", "ResidualResponse"]

# Largest default grid evaluated at once (points): a larger one (e.g. 61**4
# for four parameters) is refused with the estimate before anything is
# built.  Explicit params are the caller's choice.
_MAX_GRID_POINTS = 2_000_000


class ResidualResponse:
    """Residual energy (or vibration) of several designs over parameters.

    Created by :func:`residual_response`; :meth:`plot` draws it with
    :func:`~control_shapers.residual_response_plot`.  Each parameter is
    kept as the attribute of the same name.

    Parameters
    ----------
    params : ndarray (N, nparams)
        The parameter samples.
    param_names : tuple of str
        Names of the uncertain parameters.
    values : ndarray (ndesigns, N)
        Residual energy ``F`` (``kind='energy'``) or residual vibration
        ratio ``V`` (``kind='vibration'``) of each design at each sample.
    labels : list of str
        Name of each design.
    kind : {'energy', 'vibration'}
        What `values` holds.
    shape : tuple
        Grid shape of `params` (points per parameter) for a tensor grid.
    """

    def __init__(self, params, param_names, values, labels, kind, shape):
        self.params = params
        self.param_names = tuple(param_names)
        self.values = values
        self.labels = list(labels)
        self.kind = kind
        self.shape = tuple(shape)

    def plot(self, *args, **kwargs):
        """Draw with :func:`~control_shapers.residual_response_plot`.

        Parameters
        ----------
        *args, **kwargs
            Passed to :func:`~control_shapers.residual_response_plot`.

        Returns
        -------
        control.ControlPlot
            The plot.
        """
        from ..plot import residual_response_plot  # noqa: PLC0415
        return residual_response_plot(self, *args, **kwargs)

    def __eq__(self, other):
        """Field by field, arrays by value (NaN equal to NaN): a pickled or
        deep-copied object equals its original."""
        return same_fields(self, other)

    __hash__ = None

    def __repr__(self):
        return (f"ResidualResponse({self.kind}, {len(self.labels)} design(s), "
                f"{self.params.shape[0]} samples of {self.param_names})")


def _grid_shape(num, plant):
    """Points per parameter of the default grid; refuse a grid too large
    to build, with its size and the fixes."""
    nums = [num] * plant.nparams if np.ndim(num) == 0 else list(
        np.asarray(num, dtype=object).reshape(-1))
    if len(nums) != plant.nparams:
        raise ValueError(f"num must be one count or {plant.nparams} counts "
                         f"(one per parameter), got {len(nums)}")
    shape = tuple(_validate.count(n, "num") for n in nums)
    total = float(np.prod(shape, dtype=float))
    if total > _MAX_GRID_POINTS:
        raise ValueError(
            f"the default grid of {plant.nparams} parameters would hold "
            f"{' x '.join(map(str, shape))} = {total:.3g} points, more than "
            f"{_MAX_GRID_POINTS:,}; pass a smaller num= (points per "
            "parameter) or params= (e.g. plant.samples(4096))")
    return shape


def residual_response(designs, plant, params=None, *, kind="energy", mode=0,
                      num=None):
    """Residual energy or vibration of designs across the uncertain box.

    Parameters
    ----------
    designs : design or list of designs
        Shapers, bang-bang profiles (anything with ``to_shaper()``) or
        design results with a ``shaper`` or ``profile`` field.
    plant : UncertainPlant
        The uncertain plant.
    params : array_like or dict, optional
        Parameter samples; default a uniform grid of the box with `num`
        points per parameter (default 301 for one parameter, 61 per axis
        for two or more).
    kind : {'energy', 'vibration'}
        ``F`` of Eqs. 15-16 (closed form), or the classic residual
        vibration ratio of mode `mode` (:func:`mode_residual_vibration`).
    mode : int
        Mode index for ``kind='vibration'`` (sorted by natural frequency).
    num : int or sequence of int, optional
        Points per parameter of the default grid (each >= 1).

    Returns
    -------
    ResidualResponse
        The values of every design at every sample, with ``.plot()``.

    Raises
    ------
    TypeError
        If `plant` is not an UncertainPlant or a design is not a design.
    ValueError
        For an unknown `kind`, no designs, a bad `num`, or a default grid
        of more than 2,000,000 points (estimated before it is built:
        pass a smaller `num` or explicit `params`, e.g. Sobol samples from
        ``plant.samples``).

    Examples
    --------
    >>> import control_shapers as cs
    >>> from control_shapers import paper
    >>> plant = paper.spring_mass_dashpot()
    >>> resp = cs.residual_response([cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)],
    ...                             plant, num=5)
    >>> resp.values.shape
    (2, 5)
    """
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be a control_shapers.UncertainPlant")
    if kind not in ("energy", "vibration"):
        raise ValueError(f"kind must be 'energy' or 'vibration', got {kind!r}")
    items = list(designs) if isinstance(designs, (list, tuple)) else [designs]
    if not items:
        raise ValueError("designs must not be empty")
    steps = [_as_command(d) for d in items]
    if params is None:
        if num is None:
            num = 301 if plant.nparams == 1 else 61
        shape = _grid_shape(num, plant)
        params = plant.grid(num)
    else:
        params = plant.as_params(params)
        shape = (params.shape[0],)
    if kind == "energy":
        engine = ResidualEngine(plant, params)
        values = np.stack([_command_energy(engine, s, None) for s in steps])
    else:
        values = np.stack([mode_residual_vibration(plant, s, params,
                                                   mode=mode)
                           for s in steps])
    labels = [s.name or f"design[{k}]" for k, s in enumerate(steps)]
    return ResidualResponse(params, plant.names, values, labels, kind, shape)


def _as_command(design):
    """A smoother, or a smoother design's result, as it is; any other
    design as its step sequence."""
    inner = design.get("smoother") if isinstance(design, dict) else design
    return inner if isinstance(inner, Smoother) else _as_steps(design)
