"""Design sweeps over operating points, serial or on any executor.

Large studies (a shaper for each of hundreds of operating points, such as
a crane over its cable lengths) are independent designs.
:func:`design_sweep` runs them in order, or in chunks on any
:class:`concurrent.futures.Executor`, which includes Dask's
(``distributed.Client(...).get_executor()``), and returns the results in
the order of the points, equal to the serial run.
"""

import concurrent.futures
import contextlib
import ipaddress
import math
import numbers
import os
import socket
import time

import control as ct

from .. import _validate
from ..exceptions import ShaperWarning, _warn

__all__ = ["design_sweep", "map_chunks"]

# Automatic chunking: below this much estimated serial work (s) the items
# run serially (task overhead would dominate); every chunk carries at
# least _MIN_CHUNK_TIME of work, and there are about _CHUNKS_PER_WORKER
# chunks per worker for load balance.
_MIN_PARALLEL_TIME = 0.05
_MIN_CHUNK_TIME = 0.05
_CHUNKS_PER_WORKER = 2
# Warn when the executor took this much longer than the serial estimate
# (plus _MIN_PARALLEL_TIME of task overhead).
_SLOWER_FACTOR = 1.1


_MISSING = object()


def _snapshot():
    """The caller's ``shapers.*`` defaults, which every task runs with."""
    return {key: value for key, value in ct.config.defaults.items()
            if key.startswith("shapers.")}


@contextlib.contextmanager
def _caller_defaults(defaults):
    """Run with the caller's ``shapers.*`` `defaults` (a worker process
    has its own, the library's unless set there), then restore the ones
    this changed.  In the caller's process nothing changes."""
    current = ct.config.defaults
    changed = {key: current.get(key, _MISSING) for key, value in
               (defaults or {}).items()
               if _differs(current.get(key, _MISSING), value)}
    current.update({key: defaults[key] for key in changed})
    try:
        yield
    finally:
        for key, old in changed.items():
            if old is _MISSING:
                current.pop(key, None)
            else:
                current[key] = old


def _differs(old, new):
    if old is new:
        return False
    try:
        return bool(old != new)
    except ValueError:      # arrays: set them anyway
        return True


def _run_chunk(function, chunk, kwargs, defaults=None):
    with _caller_defaults(defaults):
        return [function(item, **kwargs) for item in chunk]


def _timed_chunk(function, chunk, kwargs, defaults=None):
    """The chunk's results, and the CPU time (s) of the thread that ran it
    (what the chunk would cost a serial run, whatever else the worker's
    machine was doing) and its wall time (s), as a list ``[cpu,
    wall]``."""
    with _caller_defaults(defaults):
        cpu, wall = time.thread_time(), time.perf_counter()
        results = [function(item, **kwargs) for item in chunk]
        return results, [time.thread_time() - cpu,
                         time.perf_counter() - wall]


def _serial(function, items, kwargs, deadline):
    """The items run here, one by one, within the `deadline`."""
    results = []
    for item in items:
        _check_deadline(deadline, None, len(items) - len(results))
        results.append(function(item, **kwargs))
    return results


class _Run:
    """The executor, futures and deadline of one call: submits the tasks
    and collects their results, turning a dead executor or a passed
    deadline into one error that names the executor."""

    def __init__(self, executor, deadline):
        self.executor = executor
        self.deadline = deadline
        self.futures = []
        self.defaults = _snapshot()

    def name(self):
        return f"{type(self.executor).__name__} {self.executor!r:.100}"

    def submit(self, task, function, chunks, kwargs):
        try:
            for chunk in chunks:
                self.futures.append(self.executor.submit(
                    task, function, chunk, kwargs, self.defaults))
        except Exception as err:
            self.cancel()
            raise RuntimeError(
                f"the executor ({self.name()}) cannot take tasks: "
                + _CLOSED.format(err=err, kind=type(err).__name__)) from err
        return self.futures

    def cancel(self):
        for future in self.futures:
            if not future.done():
                future.cancel()

    def result(self, future):
        remaining = None if self.deadline is None else max(
            0.0, self.deadline - time.perf_counter())
        try:
            return future.result(timeout=remaining)
        except Exception as err:
            if future.done() and not future.cancelled() and \
                    not _is_executor_failure(err):
                raise     # the function's own error, as raised
            if not future.done():
                _timed_out(self)
            self.cancel()
            raise RuntimeError(
                f"the executor ({self.name()}) failed to run a task: "
                + _CLOSED.format(err=err, kind=type(err).__name__)) from err


_CLOSED = ("its workers died, or it was shut down or closed ({kind}: "
           "{err}); start a new one, or run serially (executor=None)")


def _is_executor_failure(err):
    """Whether a task's exception came from the executor, not the task."""
    return isinstance(err, (concurrent.futures.BrokenExecutor,
                            concurrent.futures.CancelledError)) or \
        type(err).__module__.partition(".")[0] == "distributed"


def _check_deadline(deadline, run, left):
    if deadline is None or time.perf_counter() < deadline:
        return
    if run is None:
        raise TimeoutError(f"timeout passed with {left} item(s) still to "
                           "run (serially, in this process)")
    _timed_out(run)


def _timed_out(run):
    pending = sum(not f.done() for f in run.futures)
    run.cancel()
    raise TimeoutError(
        f"timeout passed with {pending} of {len(run.futures)} task(s) not "
        f"finished on the executor ({run.name()}); they were cancelled "
        "(a task already running finishes, its result unused)")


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


def _is_local_host(host):
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host in ("localhost", socket.gethostname())


def _is_local(executor):
    """True if all the executor's workers are known to run on this
    machine: thread and process pools, and a Dask client whose workers
    are on loopback or this host name.  False if unknown."""
    if isinstance(executor, (concurrent.futures.ThreadPoolExecutor,
                             concurrent.futures.ProcessPoolExecutor)):
        return True
    client = getattr(executor, "_client", None)
    try:
        hosts = [w["host"] for w in
                 client.scheduler_info()["workers"].values()]
    except Exception:   # not a Dask client, or no scheduler
        return False
    return bool(hosts) and all(_is_local_host(h) for h in hosts)


def _submit(run, function, items, chunksize, kwargs):
    chunks = [items[i:i + chunksize] for i in range(0, len(items), chunksize)]
    futures = run.submit(_run_chunk, function, chunks, kwargs)
    results = []
    for future in futures:
        results.extend(run.result(future))
    return results


def _share(run, function, chunks, kwargs, pace=None, workers=1):
    """Run `chunks` on the executor while this process works through them
    from the last one: a chunk the executor has not finished when this
    process reaches it is computed here (its task is cancelled if it has
    not started, else its result is not waited for), so the executor can
    only shorten the run.

    With `pace` (s per item) this process stands by instead (the
    executor's `workers` fill the local cores) and takes the next chunk
    only while the executor is behind that pace by more than a chunk per
    worker (tasks in flight, and their start-up): with ``done`` items
    finished, from ``_SLOWER_FACTOR * pace * (done + workers * size) +
    _MIN_PARALLEL_TIME`` seconds after the submission on.

    Returns the results, the number of chunks computed here, and the
    CPU and wall times (s) of the chunks computed here and of those
    computed by the executor (each measured by the thread that ran it),
    ``[[cpu, wall] here, [cpu, wall] executor]``."""
    start = time.perf_counter()
    futures = run.submit(_timed_chunk, function, chunks, kwargs)
    results = [None] * len(chunks)
    local, local_items = 0, 0
    times = [[0.0, 0.0], [0.0, 0.0]]
    for j in range(len(chunks) - 1, -1, -1):
        while pace is not None and not futures[j].done():
            done = local_items + sum(
                len(c) for c, f, r in zip(chunks, futures, results)
                if r is None and f.done())
            ahead = done + workers * len(chunks[0])
            wait = (start + _SLOWER_FACTOR * pace * ahead
                    + _MIN_PARALLEL_TIME - time.perf_counter())
            if wait <= 0:
                break
            _check_deadline(run.deadline, run, None)
            if run.deadline is not None:
                wait = min(wait, max(run.deadline - time.perf_counter(), 0))
            pending = [f for f in futures[:j + 1] if not f.done()]
            concurrent.futures.wait(pending, timeout=wait,
                                    return_when="FIRST_COMPLETED")
        # A task cancelled elsewhere (Dask shares one task among equal
        # chunks, and this process cancels the ones it computes) is
        # computed here too.
        if futures[j].done() and not futures[j].cancelled():
            continue
        _check_deadline(run.deadline, run, None)
        futures[j].cancel()
        results[j], seconds = _timed_chunk(function, chunks[j], kwargs)
        times[0] = [t + dt for t, dt in zip(times[0], seconds)]
        local += 1
        local_items += len(chunks[j])
    for j, future in enumerate(futures):
        if results[j] is None:
            results[j], seconds = run.result(future)
            times[1] = [t + dt for t, dt in zip(times[1], seconds)]
    return [r for chunk in results for r in chunk], local, times


def map_chunks(function, items, *, executor=None, chunksize=None,
               timeout=None, **kwargs):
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
        Items per submitted task (>= 1), all computed by the executor.
        Default: chosen from the task size, see Notes.
    timeout : float, optional
        Seconds (> 0) the whole call may take; default no limit.  When it
        has passed, the tasks not finished are cancelled and
        ``TimeoutError`` is raised.  Work in this process (a serial run,
        the first item, chunks computed here) is checked between items.
    **kwargs
        Passed to every call of `function`.

    Returns
    -------
    list
        The results, in the order of `items`.

    Raises
    ------
    TimeoutError
        If `timeout` passed before the results were in.
    RuntimeError
        If the executor cannot run the tasks (its workers died, or it was
        shut down or its Dask client closed); the message names the
        executor and the original error is the ``__cause__``.  An
        exception raised by `function` itself propagates unchanged.

    Warns
    -----
    ShaperWarning
        With the default `chunksize`, if the call took longer than 1.1
        times the serial estimate (see Notes) plus 0.05 s: run serially
        or give a larger `chunksize`.

    Notes
    -----
    With the default `chunksize` the first item runs in this process,
    alone, and is timed by the wall clock (``w0``) and by the CPU clock
    of this thread (``c0``, :func:`time.thread_time`).  If the rest is
    estimated under 0.05 s (``w0`` per item) it runs serially too, as
    task overhead would dominate.  Else it is split into about two
    chunks per worker of at least 0.05 s each, and:

    * if the executor's workers run on this machine (thread or process
      pools, a Dask cluster on loopback or this host) and already fill
      its cores (workers >= ``os.cpu_count()``), this process stands by:
      it takes a chunk from the end only while the executor is behind
      the serial pace ``w0`` per item (with a factor 1.1 and 0.05 s of
      slack), so a stalled executor cannot stall the run;
    * else this process counts as one more worker and computes the
      chunks from the last one at once; a chunk the executor has not
      finished when this process gets there is computed here (a
      cancelled task, or a result not waited for).

    The warning compares the whole call with the serial estimate
    ``w0 + r * C``.  ``C`` is the CPU time of the rest: the chunks'
    thread CPU times (:func:`time.thread_time`), measured where each one
    ran and added up, the work a serial run would do.  ``r`` is the wall
    time per CPU second that a lone process sees on this machine, the
    lowest of these samples of it: ``w0 / c0`` (the first item ran
    alone, before any task: unbiased, but short), the same ratio of the
    chunks computed here if this process computed at once, and that of
    the executor's chunks if it stood by (its workers filled the cores,
    so each saw a lone process's load plus the others').  The samples
    taken during the run can only be inflated by its own contention
    (oversubscribed cores, a thread pool's GIL), so the lowest errs
    towards a warning.  Neither the wall time per item during the run
    (inflated by that contention) nor the first item's time times the
    items (one sample, and the first design is often not a typical one)
    is a fair serial time.  The thread CPU clock does not count work
    handed to other threads (a multithreaded BLAS; Dask's workers use
    one thread), and a function that mostly waits (I/O, a remote
    service) has little CPU time to go by: pass a `chunksize` there.

    Every task runs with the caller's ``shapers.*`` defaults of
    ``control.config.defaults``, as they were when the call started (a
    worker process has its own, which are restored after the task).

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
    deadline = None if timeout is None else (
        time.perf_counter() + _validate.positive(timeout, "timeout"))
    if executor is None:
        return _serial(function, items, kwargs, deadline)
    if not isinstance(executor, concurrent.futures.Executor):
        raise TypeError("executor must be a concurrent.futures.Executor, got "
                        f"{type(executor).__name__}")
    run = _Run(executor, deadline)
    if chunksize is not None or not items:
        return _submit(run, function, items, chunksize or 1, kwargs)
    start, cpu = time.perf_counter(), time.thread_time()
    first = function(items[0], **kwargs)
    wall, cpu = time.perf_counter() - start, time.thread_time() - cpu
    rest = items[1:]
    if not rest or wall * len(rest) < _MIN_PARALLEL_TIME:
        return [first] + _serial(function, rest, kwargs, deadline)
    workers = _workers(executor)
    standby = _is_local(executor) and workers >= (os.cpu_count() or 1)
    shares = workers if standby else workers + 1
    size = max(math.ceil(len(rest) / (_CHUNKS_PER_WORKER * shares)),
               math.ceil(_MIN_CHUNK_TIME / max(wall, 1e-9)))
    chunks = [rest[i:i + size] for i in range(0, len(rest), size)]
    results, local, (here, there) = _share(
        run, function, chunks, kwargs, pace=wall if standby else None,
        workers=workers)
    elapsed = time.perf_counter() - start
    # Samples of a lone process's wall/CPU ratio (see Notes); a CPU clock
    # too coarse for them (CPU time 0) gives none.
    samples = [(wall, cpu), (here[1], here[0])]
    if standby:
        samples.append((there[1], there[0]))
    ratio = min((w / c for w, c in samples if c > 0), default=1.0)
    work = here[0] + there[0]
    # The whole call (the first item, asking the executor its workers,
    # submitting, collecting) against the first item and the rest.
    estimate = wall + ratio * work
    if elapsed > _SLOWER_FACTOR * estimate + _MIN_PARALLEL_TIME:
        where = ("this process standing by" if standby else
                 "this process computing from the end")
        _warn(
            f"the executor took {elapsed:.3g} s for {len(items)} items (the "
            f"first here, then {len(chunks)} chunks of {size} on {workers} "
            f"worker(s), {where}; {local} chunk(s) computed here), against "
            f"about {estimate:.3g} s serially (the first item's {wall:.3g} "
            f"s, then {work:.3g} s of CPU time at {ratio:.3g} s wall per "
            "CPU second): run serially "
            "(executor=None) or pass a larger chunksize",
            ShaperWarning)
    return [first] + results


def design_sweep(design, points, *, executor=None, chunksize=None,
                 timeout=None, **kwargs):
    r"""Run one design per operating point.

    Parameters
    ----------
    design : callable
        ``design(point, **kwargs)`` returns a design (a shaper, a
        :class:`~control_shapers.DesignResult`, ...).  For example a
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
    timeout : float, optional
        Seconds (> 0) the whole sweep may take (default no limit); then
        the unfinished tasks are cancelled and ``TimeoutError`` is raised
        (see :func:`map_chunks`).
    **kwargs
        Passed to every `design` call.

    Returns
    -------
    list
        One design per point, in the order of `points`.

    Raises
    ------
    TimeoutError
        If `timeout` passed before the designs were in.
    RuntimeError
        If the executor cannot run the tasks (dead workers, a shut-down
        pool, a closed Dask client); the message names the executor.

    Notes
    -----
    Every design runs with the caller's ``shapers.*`` defaults (such as
    ``ct.set_defaults('shapers', vtol=0.01)``) as they were when the
    sweep started, on every worker.

    Examples
    --------
    A ZV shaper for a crane at each cable length (pendulum, undamped
    natural frequency :math:`\sqrt{g / L}` rad/s):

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
                      chunksize=chunksize, timeout=timeout, **kwargs)
