"""Design sweeps over operating points, serial or on any executor.

Large studies (a shaper for each of hundreds of operating points, such as
a crane over its cable lengths) are independent designs.
:func:`design_sweep` runs them in order, or in chunks on any
:class:`concurrent.futures.Executor`, which includes Dask's
(``distributed.Client(...).get_executor()``), and returns the results in
the order of the points, equal to the serial run.
"""

import concurrent.futures
import math
import numbers
import os
import time
import warnings

from . import _validate
from .exceptions import ShaperWarning

__all__ = ["design_sweep", "map_chunks"]

# Automatic chunking: below this much estimated serial work (s) the items
# run serially (task overhead would dominate); every chunk carries at
# least _MIN_CHUNK_TIME of work, and there are about _CHUNKS_PER_WORKER
# chunks per worker for load balance.
_MIN_PARALLEL_TIME = 0.05
_MIN_CHUNK_TIME = 0.05
_CHUNKS_PER_WORKER = 2
# Warn when the executor took this much longer than the serial estimate.
_SLOWER_FACTOR = 1.1


def _run_chunk(function, chunk, kwargs):
    return [function(item, **kwargs) for item in chunk]


def _workers(executor):
    """Number of parallel workers of an executor (best effort)."""
    count = getattr(executor, "_max_workers", None)
    if isinstance(count, numbers.Integral) and count > 0:
        return int(count)
    client = getattr(executor, "_client", None)     # distributed's executor
    try:
        return max(1, int(sum(client.nthreads().values())))
    except Exception:   # not a Dask client, or no scheduler: a guess
        return os.cpu_count() or 1


def _submit(executor, function, items, chunksize, kwargs):
    chunks = [items[i:i + chunksize] for i in range(0, len(items), chunksize)]
    futures = [executor.submit(_run_chunk, function, chunk, kwargs)
               for chunk in chunks]
    results = []
    for future in futures:
        results.extend(future.result())
    return results


def _share(executor, function, items, size, kwargs):
    """`items` in chunks on the executor, while this process works through
    the chunks from the last one: a chunk the executor has not finished
    when this process reaches it is computed here (its task is cancelled
    if it has not started, else its result is not waited for), so the
    executor can only shorten the run.  Returns the results, the number
    of chunks computed here and their time per item (None if none)."""
    chunks = [items[i:i + size] for i in range(0, len(items), size)]
    futures = [executor.submit(_run_chunk, function, chunk, kwargs)
               for chunk in chunks]
    results = [None] * len(chunks)
    local, local_items, local_time = 0, 0, 0.0
    for j in range(len(chunks) - 1, -1, -1):
        if futures[j].done():
            continue
        futures[j].cancel()
        start = time.perf_counter()
        results[j] = _run_chunk(function, chunks[j], kwargs)
        local_time += time.perf_counter() - start
        local += 1
        local_items += len(chunks[j])
    for j, future in enumerate(futures):
        if results[j] is None:
            results[j] = future.result()
    per_item = local_time / local_items if local_items else None
    return [r for chunk in results for r in chunk], local, per_item


def map_chunks(function, items, *, executor=None, chunksize=None, **kwargs):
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
    chunksize : int, optional
        Items per submitted task (>= 1).  Default: chosen from the task
        size.  The first item then runs in this process and is timed;
        if all the work is estimated under 0.05 s the rest runs serially
        too (task overhead would dominate), else the rest is split into
        about two chunks per worker (this process counting as one) of
        at least 0.05 s each.  While the executor works, this process
        computes the chunks from the last one, and any chunk the
        executor has not finished when it gets there (a cancelled task,
        or a result not waited for), so that a slow or loaded executor
        cannot make the run much slower than the serial one.  A
        :class:`~control_shapers.exceptions.ShaperWarning` says so if it
        still took longer than the serial estimate: run serially or give
        a larger `chunksize`.
    **kwargs
        Passed to every call.

    Returns
    -------
    list
        The results, in the order of `items`.

    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.map_chunks(abs, [-1, 2, -3])
    [1, 2, 3]
    """
    if not callable(function):
        raise TypeError("function must be callable: function(item, **kwargs)")
    try:
        items = list(items)
    except TypeError:
        raise TypeError("items must be an iterable of arguments, got "
                        f"{type(items).__name__}") from None
    if chunksize is not None:
        chunksize = _validate.count(chunksize, "chunksize")
    if executor is None:
        return _run_chunk(function, items, kwargs)
    if not isinstance(executor, concurrent.futures.Executor):
        raise TypeError("executor must be a concurrent.futures.Executor, got "
                        f"{type(executor).__name__}")
    if chunksize is not None or not items:
        return _submit(executor, function, items, chunksize or 1, kwargs)
    start = time.perf_counter()
    first = function(items[0], **kwargs)
    each = time.perf_counter() - start
    rest = items[1:]
    estimate = each * len(rest)
    if not rest or estimate < _MIN_PARALLEL_TIME:
        return [first] + _run_chunk(function, rest, kwargs)
    # This process works too (see _share): one more worker.
    workers = _workers(executor) + 1
    size = max(math.ceil(len(rest) / (_CHUNKS_PER_WORKER * workers)),
               math.ceil(_MIN_CHUNK_TIME / max(each, 1e-9)))
    start = time.perf_counter()
    results, _, per_item = _share(executor, function, rest, size, kwargs)
    elapsed = time.perf_counter() - start
    # The serial estimate from the fastest measured item time (the first
    # item, or this process's chunks).
    if per_item is not None:
        estimate = min(each, per_item) * len(rest)
    if elapsed > _SLOWER_FACTOR * estimate + _MIN_PARALLEL_TIME:
        warnings.warn(
            f"the executor took {elapsed:.3g} s for {len(rest)} items in "
            f"chunks of {size} on {workers - 1} worker(s) and this "
            f"process, against about "
            f"{estimate:.3g} s serially (from the first item): run "
            "serially (executor=None) or pass a larger chunksize",
            ShaperWarning, stacklevel=2)
    return [first] + results


def design_sweep(design, points, *, executor=None, chunksize=None,
                 **kwargs):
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
    chunksize : int, optional
        Designs per submitted task (>= 1); default chosen from the time
        of the first design, which runs in this process (see
        :func:`map_chunks`): never many tiny tasks.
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
    if isinstance(points, (str, bytes)) or not hasattr(points, "__iter__"):
        raise TypeError("points must be an iterable of operating points, got "
                        f"{type(points).__name__}")
    return map_chunks(design, points, executor=executor,
                      chunksize=chunksize, **kwargs)
