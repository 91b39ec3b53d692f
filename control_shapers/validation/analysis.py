"""Robustness analysis: Monte Carlo residual energy, digitisation residuals.

:func:`monte_carlo` samples the uncertain parameters of an
:class:`~control_shapers.UncertainPlant` (uniform over the box, or from its
Gaussian distribution) and evaluates the residual energy of each shaper in
closed form with :class:`~control_shapers.ResidualEngine`, in chunks so
that memory stays bounded, optionally in parallel.  The result holds the
samples, the costs and a table of percentiles, and plots the distributions
with :func:`~control_shapers.monte_carlo_plot`.

:func:`digitize_residuals` tabulates the residual vibration each method of
:meth:`Shaper.digitize <control_shapers.Shaper.digitize>` leaves.
"""

import concurrent.futures
import time
import warnings

import numpy as np

from .. import _validate
from ..plants.uncertain import UncertainPlant
from ..residual._equal import same_fields
from ..residual.engine import ResidualEngine
from ..shapers.shaper import Shaper
from . import _table
from .sweep import map_chunks

__all__ = ["monte_carlo", "MonteCarloResult", "digitize_residuals"]

_METHODS = ("sobol", "halton", "random", "gaussian")
# Largest memory (bytes) of the samples and costs that monte_carlo keeps:
# beyond it the call is refused with the estimate (chunks bound only the
# working memory of the evaluation).
_MAX_RESULT_BYTES = 2 * 1024 ** 3


class MonteCarloResult:
    """Result of :func:`monte_carlo`.

    Created by :func:`monte_carlo`; each parameter is kept as the
    attribute of the same name.

    Parameters
    ----------
    samples : ndarray (n, nparams)
        The parameter samples.
    names : list of str
        Parameter names (columns of `samples`).
    shapers : list of Shaper
        The shapers evaluated.
    labels : list of str
        One label per shaper: its name, or ``'shaper[i]'``; a repeated
        one numbered (the second ``'ZV'`` is ``'ZV (2)'``).
    costs : ndarray (nshapers, n)
        Residual energy ``F`` of each shaper at each sample (unweighted;
        units: square root of the plant's energy units).
    percentiles : ndarray
        The percentile levels (0-100).
    method : str
        How the samples were drawn.
    elapsed : float
        Wall-clock time of the evaluation in seconds.

    Attributes
    ----------
    table : ndarray (nshapers, len(percentiles))
        The percentiles of `costs` for each shaper.
    mean : ndarray (nshapers,)
        Mean residual energy of each shaper.
    nsamples : int
        Number of samples.
    """

    def __init__(self, samples, names, shapers, labels, costs, percentiles,
                 method, elapsed):
        self.samples = samples
        self.names = list(names)
        self.shapers = list(shapers)
        self.labels = list(labels)
        self.costs = costs
        self.percentiles = np.asarray(percentiles, dtype=float)
        self.table = np.percentile(costs, self.percentiles, axis=1).T
        self.mean = costs.mean(axis=1)
        self.method = method
        self.elapsed = elapsed

    @property
    def nsamples(self):
        """Number of samples."""
        return self.samples.shape[0]

    def percentile(self, q, shaper=None):
        """Percentile `q` (0-100) of the residual energy.

        Parameters
        ----------
        q : float or array_like
            Percentile level(s).
        shaper : int or str, optional
            Index or label of one shaper; default all.

        Returns
        -------
        float or ndarray
            The residual energy ``F`` at that level: shape of `q` for one
            shaper, with a leading shaper axis for all.
        """
        costs = self.costs if shaper is None else self.costs[
            self._index(shaper)]
        return np.percentile(costs, q, axis=-1)

    def _index(self, shaper):
        if isinstance(shaper, str):
            if shaper not in self.labels:
                raise ValueError(f"shaper must be one of {self.labels}, got "
                                 f"{shaper!r}")
            return self.labels.index(shaper)
        index = _validate.count(shaper, "shaper", minimum=0)
        if index >= len(self.labels):
            raise ValueError(f"shaper must be < {len(self.labels)}")
        return index

    def __str__(self):
        # Costs in .4e (10 columns); names cut and columns wrapped into
        # blocks so that every line fits 79 columns (a docs page).
        columns = [(head, [_table.number(v, 10, digits=5, style="e")
                           for v in values])
                   for head, values in zip(
                       [*_table.percentile_headers(self.percentiles, 10),
                        "mean"], [*self.table.T, self.mean])]
        lines = [f"Monte Carlo residual energy, {self.nsamples} samples "
                 f"({self.method})"]
        lines += _table.blocks("shaper", self.labels, columns, 79)
        return "\n".join(lines)

    def __eq__(self, other):
        """Field by field, arrays by value (NaN equal to NaN): a pickled or
        deep-copied object equals its original."""
        return same_fields(self, other)

    __hash__ = None

    def __repr__(self):
        return (f"MonteCarloResult(nsamples={self.nsamples}, "
                f"shapers={self.labels!r}, method={self.method!r})")

    def plot(self, *args, **kwargs):
        """Plot the distributions with :func:`monte_carlo_plot
        <control_shapers.monte_carlo_plot>`.

        Parameters
        ----------
        *args, **kwargs
            Passed to :func:`~control_shapers.monte_carlo_plot`.

        Returns
        -------
        control.ControlPlot
            The plot.
        """
        from ..plot import monte_carlo_plot  # noqa: PLC0415 (plot imports us)
        return monte_carlo_plot(self, *args, **kwargs)


def _check_seed(seed):
    """Refuse a seed numpy would reject deep inside the sampler."""
    if seed is None or isinstance(seed, np.random.Generator):
        return
    if isinstance(seed, (bool, np.bool_)) or not isinstance(
            seed, (int, np.integer)):
        raise TypeError("seed must be None, an integer >= 0 or a "
                        f"numpy.random.Generator, got {type(seed).__name__}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")


def _levels(percentiles):
    """The percentile levels as a 1-D float array in [0, 100]."""
    try:
        levels = np.asarray(percentiles, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError("percentiles must be numbers in [0, 100], got "
                        f"{percentiles!r:.60}") from None
    if isinstance(percentiles, str) or levels.size == 0 or not np.all(
            (levels >= 0) & (levels <= 100)):
        raise ValueError("percentiles must be values in [0, 100], got "
                         f"{percentiles!r:.60}")
    return levels


def _chunk_costs(params, plant, shapers):
    """Residual energy (nshapers, len(params)) on one chunk of samples."""
    # A chunk is used once: do not keep its models in the plant's cache.
    engine = ResidualEngine(plant, params, cache=False)
    return np.array([np.sqrt(np.maximum(
        engine.energy_squared(s.amplitudes, s.times), 0.0)) for s in shapers])


def monte_carlo(plant, shapers, num=10000, *, method="sobol", seed=None,
                percentiles=(50, 90, 95, 99, 100), chunksize=20000,
                executor=None):
    """Monte Carlo distribution of the residual energy over uncertain
    parameters.

    Draws `num` samples of the plant's uncertain parameters and evaluates
    the residual energy ``F`` (Eqs. 15-16, at each shaper's last impulse)
    of a step through every shaper at every sample, in closed form.

    Parameters
    ----------
    plant : UncertainPlant
        The uncertain plant.  A ``vectorized=True`` plant builds a chunk
        of systems at once and is much faster.
    shapers : Shaper or list of Shaper
        The shapers (time-delay filters) to compare.
    num : int, optional
        Number of samples, default 10000.
    method : {'sobol', 'halton', 'random', 'gaussian'}, optional
        Uniform samples over the box (scrambled Sobol or Halton
        sequences, or pseudo-random), or draws from the plant's
        :class:`~control_shapers.Gaussian` distribution truncated to the
        box (see :meth:`UncertainPlant.samples`).  Default 'sobol'.
    seed : int or numpy.random.Generator, optional
        Seed for reproducible samples.
    percentiles : sequence of float, optional
        Percentile levels (0-100) to tabulate; default
        ``(50, 90, 95, 99, 100)``.
    chunksize : int, optional
        Samples evaluated at once (bounds the memory: about
        ``chunksize * n_states**2 * 50`` bytes); default 20000.
    executor : concurrent.futures.Executor, optional
        Evaluate the chunks with ``executor.submit`` (e.g. a
        ``ThreadPoolExecutor``); the numbers are the same as serially.

    Returns
    -------
    MonteCarloResult
        With ``samples``, ``costs`` (nshapers, num), ``table`` of
        percentiles, ``mean`` and ``plot()``.

    Raises
    ------
    TypeError
        If `plant` is not an UncertainPlant, `shapers` are not shapers,
        `seed` is not an integer or Generator, `percentiles` are not
        numbers, or `executor` is not a ``concurrent.futures.Executor``.
    ValueError
        For a bad `num`, `method`, `seed`, `percentiles` or `chunksize`,
        or a `num` whose samples and costs would exceed 2 GiB (estimated
        before anything is drawn).

    Examples
    --------
    >>> import control_shapers as cs
    >>> plant = cs.UncertainPlant(
    ...     lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {'k': (0.7, 1.3)},
    ...     nominal={'k': 1.0}, vectorized=True)
    >>> mc = cs.monte_carlo(plant, [cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)],
    ...                     num=1024, seed=0)
    >>> mc.costs.shape
    (2, 1024)
    >>> bool(mc.percentile(95, 'ZVD') < mc.percentile(95, 'ZV'))
    True
    """
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be a control_shapers.UncertainPlant, got "
                        f"{type(plant).__name__}")
    shaper_list = list(shapers) if isinstance(shapers, (list, tuple)) \
        else [shapers]
    if not shaper_list:
        raise ValueError("shapers must not be empty")
    for s in shaper_list:
        if not isinstance(s, Shaper):
            raise TypeError("shapers must be control_shapers.Shaper objects, "
                            f"got {type(s).__name__}")
    num = _validate.count(num, "num", minimum=1)
    if not isinstance(method, str) or method not in _METHODS:
        raise ValueError(f"method must be one of {_METHODS}, got {method!r}")
    _check_seed(seed)
    chunksize = _validate.count(chunksize, "chunksize", minimum=1)
    levels = _levels(percentiles)
    size = 8.0 * num * (plant.nparams + len(shaper_list))
    if size > _MAX_RESULT_BYTES:
        raise ValueError(
            f"num={num} samples would keep about {size / 1024 ** 3:.3g} GiB "
            f"of samples and costs (limit {_MAX_RESULT_BYTES / 1024 ** 3:g} "
            "GiB); pass a smaller num (the percentiles converge as "
            "1/sqrt(num)), or run several seeds and combine them")
    if executor is not None and not isinstance(
            executor, concurrent.futures.Executor):
        raise TypeError("executor must be a concurrent.futures.Executor, got "
                        f"{type(executor).__name__}")

    start = time.perf_counter()
    with warnings.catch_warnings():
        # Sobol points of any n are valid samples; only their balance
        # properties need a power of 2.
        warnings.filterwarnings("ignore", message=".*balance properties")
        samples = plant.samples(num, method=method, seed=seed)
    chunks = [samples[i:i + chunksize] for i in range(0, num, chunksize)]
    # The chunk-and-submit path of every large study (sweep.map_chunks).
    parts = map_chunks(_chunk_costs, chunks, executor=executor, plant=plant,
                       shapers=shaper_list)
    costs = np.concatenate(parts, axis=1)
    elapsed = time.perf_counter() - start
    labels = _table.unique_names([s.name or f"shaper[{i}]"
                                  for i, s in enumerate(shaper_list)])
    return MonteCarloResult(samples, plant.names, shaper_list, labels, costs,
                            levels, method, elapsed)


def digitize_residuals(shaper, dt, *, wn=None, zeta=None,
                       methods=("nearest", "linear", "split")):
    """Residual vibration each digitisation method leaves at the design mode.

    Parameters
    ----------
    shaper : Shaper
        The continuous-time shaper.
    dt : float
        Sample time in seconds (> 0).
    wn : float, optional
        Undamped natural frequency of the design mode, rad/s; default
        that of the shaper's one design mode
        (:attr:`Shaper.design_poles`; a cascade of copies of one shaper,
        such as ``ZV * ZV``, has one).
    zeta : float, optional
        Damping ratio of the mode; default that of the design mode (0 if
        `wn` is given).
    methods : str or sequence of str, optional
        Method(s) of :meth:`Shaper.digitize` to compare, among
        ``'nearest'``, ``'linear'`` and ``'split'`` (a single string is
        one method).

    Returns
    -------
    dict
        ``{method: V}``: the residual vibration ratio of the digitised
        shaper at the design mode (1.0 = unshaped); also ``'continuous'``
        for the shaper itself.

    Raises
    ------
    ValueError
        If no design mode is given and the shaper has none, or it has
        several (give `wn`), or a method is unknown.

    Examples
    --------
    >>> import control_shapers as cs
    >>> report = cs.digitize_residuals(cs.ZV.from_hz(45.0), 1e-3)
    >>> round(report['nearest'], 4), bool(report['split'] < 1e-12)
    (0.0157, True)
    """
    if not isinstance(shaper, Shaper):
        raise TypeError(f"shaper must be a control_shapers.Shaper, got "
                        f"{type(shaper).__name__}")
    if isinstance(methods, str):
        methods = (methods,)       # one method, not its letters
    try:
        methods = tuple(methods)
    except TypeError:
        raise TypeError(f"methods must be a method name or a sequence of "
                        f"them, got {methods!r}") from None
    for method in methods:
        if method not in ("nearest", "linear", "split"):
            raise ValueError(f"methods must be among 'nearest', 'linear' "
                             f"and 'split', got {method!r}")
    if wn is None:
        poles = shaper.design_poles
        if poles.size > 1:
            raise ValueError(
                f"the shaper has {poles.size} design modes (wn = "
                f"{', '.join(f'{abs(p):.4g}' for p in poles)} rad/s); give "
                "wn (and zeta) to choose the one to report")
        if poles.size == 0:
            raise ValueError("wn is required: the shaper has no design "
                             "mode (a plain impulse sequence)")
        wn = float(abs(poles[0]))
        if zeta is None:
            zeta = float(-poles[0].real / abs(poles[0]))
    zeta = 0.0 if zeta is None else zeta
    wn = _validate.natural_frequency(wn)
    zeta = _validate.damping_ratio(zeta)
    report = {"continuous": float(shaper.residual_vibration(wn, zeta))}
    for method in methods:
        digital = shaper.digitize(dt, method, wn=wn, zeta=zeta)
        report[method] = float(digital.residual_vibration(wn, zeta))
    return report
