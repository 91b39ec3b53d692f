"""Design sweeps over operating points, serial or on any executor.

Large studies (a shaper for each of hundreds of operating points, such as
a crane over its cable lengths) are independent designs.
:func:`design_sweep` runs them in order, or in chunks on any
:class:`concurrent.futures.Executor`, which includes Dask's
(``distributed.Client(...).get_executor()``), and returns the results in
the order of the points, equal to the serial run.
"""

import concurrent.futures
import numbers

from . import _validate

__all__ = ["design_sweep", "map_chunks"]


def _run_chunk(function, chunk, kwargs):
    return [function(item, **kwargs) for item in chunk]


def map_chunks(function, items, *, executor=None, chunksize=1, **kwargs):
    """``[function(item, **kwargs) for item in items]``, optionally in
    parallel.

    Parameters
    ----------
    function : callable
        Called as ``function(item, **kwargs)``.  With a process-based
        executor it must be picklable (a module-level function;
        Dask pickles closures and lambdas too).
    items : iterable
        The arguments, one call each.
    executor : concurrent.futures.Executor, optional
        Where the chunks run (``ThreadPoolExecutor``,
        ``ProcessPoolExecutor``, ``distributed.Client.get_executor()``,
        ...); default: serially in this process.
    chunksize : int
        Items per submitted task (>= 1): larger chunks amortise the task
        overhead.
    **kwargs
        Passed to every call.

    Returns
    -------
    list
        The results, in the order of `items`.
    """
    items = list(items)
    chunksize = _validate.count(chunksize, "chunksize")
    if executor is None:
        return _run_chunk(function, items, kwargs)
    if not isinstance(executor, concurrent.futures.Executor):
        raise TypeError("executor must be a concurrent.futures.Executor, got "
                        f"{type(executor).__name__}")
    chunks = [items[i:i + chunksize] for i in range(0, len(items), chunksize)]
    futures = [executor.submit(_run_chunk, function, chunk, kwargs)
               for chunk in chunks]
    results = []
    for future in futures:
        results.extend(future.result())
    return results


def design_sweep(design, points, *, executor=None, chunksize=1, **kwargs):
    """Run one design per operating point.

    Parameters
    ----------
    design : callable
        ``design(point, **kwargs)`` returns a design (a shaper, a
        :class:`~control_shapers.MinimaxResult`, ...).  For example a
        function that builds the :class:`~control_shapers.UncertainPlant`
        at an operating point and calls
        :func:`~control_shapers.minimax_design`.
    points : iterable
        The operating points (numbers, dicts, plants, ...), passed to
        `design` one at a time.
    executor : concurrent.futures.Executor, optional
        Run the designs in chunks on this executor (threads, processes or
        a Dask cluster's ``client.get_executor()``); default serial.  Every
        design is deterministic and runs on its own, so the results equal
        the serial run; workers with other BLAS threading (Dask limits it)
        can change the floating-point summation order, and with it an
        optimizer's answer within its tolerance.
    chunksize : int
        Designs per submitted task (>= 1).
    **kwargs
        Passed to every `design` call.

    Returns
    -------
    list
        One design per point, in the order of `points`.

    Examples
    --------
    A ZV shaper for a crane at each cable length (pendulum, undamped
    natural frequency ``sqrt(g / L)`` rad/s):

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> def crane_zv(length, g=9.81):
    ...     return cs.ZV(np.sqrt(g / length))
    >>> shapers = cs.design_sweep(crane_zv, [2.0, 5.0, 10.0])
    >>> [round(s.duration, 3) for s in shapers]
    [1.419, 2.243, 3.172]
    """
    if not callable(design):
        raise TypeError("design must be callable: design(point, **kwargs)")
    if isinstance(points, (str, bytes)) or isinstance(points, numbers.Number):
        raise TypeError("points must be an iterable of operating points")
    return map_chunks(design, points, executor=executor,
                      chunksize=chunksize, **kwargs)
