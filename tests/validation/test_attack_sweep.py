"""Attacks on the sweeps' executors: the caller's defaults on workers,
timeouts, dead pools, closed clients and killed Dask workers."""

import concurrent.futures
import os
import time
import warnings

import control as ct
import numpy as np
import pytest
from fuzzlib import fuzz_settings
from hypothesis import given
from hypothesis import strategies as st

import control_shapers as cs


def vtol_default(_item):
    """The ``shapers.vtol`` default where the task runs (picklable)."""
    return ct.config.defaults["shapers.vtol"]


def ei_design(wn):
    """An EI shaper designed with the defaults: its tolerance and first
    amplitude (undamped: ``(1 + vtol) / 4``)."""
    shaper = cs.EI(wn)
    return shaper.vtol, float(shaper.amplitudes[0])


def die(_item):
    os._exit(3)


def fails(item):
    raise ValueError(f"item {item} is bad")


def nap(seconds):
    time.sleep(seconds)
    return seconds


@pytest.fixture
def process_pool():
    # Started (forked) before the defaults change: its workers hold the
    # library's defaults, as workers started anywhere else do.
    with concurrent.futures.ProcessPoolExecutor(max_workers=1) as pool:
        assert pool.submit(vtol_default, 0).result() == 0.05
        yield pool


@pytest.mark.parametrize("chunksize", [1, None])
def test_workers_get_the_callers_defaults(process_pool, chunksize):
    ct.set_defaults("shapers", vtol=0.01)
    out = cs.design_sweep(vtol_default, range(6), executor=process_pool,
                          chunksize=chunksize)
    assert out == [0.01] * 6
    # The worker's own defaults are restored after the task.
    assert process_pool.submit(vtol_default, 0).result() == 0.05


def test_a_real_design_on_a_worker_uses_the_callers_vtol(process_pool):
    ct.set_defaults("shapers", vtol=0.02)
    serial = cs.design_sweep(ei_design, [3.0, 5.0])
    parallel = cs.design_sweep(ei_design, [3.0, 5.0], executor=process_pool,
                               chunksize=1)
    assert serial == parallel
    np.testing.assert_allclose(parallel, [(0.02, 1.02 / 4)] * 2, rtol=1e-12)


def test_thread_pool_leaves_the_defaults_alone():
    ct.set_defaults("shapers", vtol=0.03)
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        assert cs.map_chunks(vtol_default, range(4), executor=pool,
                             chunksize=1) == [0.03] * 4
    assert ct.config.defaults["shapers.vtol"] == 0.03


def test_a_killed_process_pool_is_a_library_error():
    with concurrent.futures.ProcessPoolExecutor(max_workers=1) as pool:
        with pytest.raises(RuntimeError, match=r"the executor \("
                           r"ProcessPoolExecutor .*its workers died") as err:
            cs.map_chunks(die, [1, 2], executor=pool, chunksize=1)
        assert isinstance(err.value.__cause__,
                          concurrent.futures.process.BrokenProcessPool)
        # Broken for good: the next call cannot even submit.
        with pytest.raises(RuntimeError, match="cannot take tasks"):
            cs.map_chunks(abs, [1], executor=pool, chunksize=1)


def test_a_shut_down_pool_is_a_library_error():
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=1)
    pool.shutdown()
    for chunksize in (1, None):
        with pytest.raises(RuntimeError, match=r"ThreadPoolExecutor.*cannot "
                                               r"take tasks"):
            cs.design_sweep(nap, [0.02] * 8, executor=pool,
                            chunksize=chunksize)


def test_the_functions_own_error_is_not_the_executors():
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        with pytest.raises(ValueError, match="item 1 is bad"):
            cs.map_chunks(fails, [1, 2], executor=pool, chunksize=1)
        # A TimeoutError of the function's own is its own too.
        with pytest.raises(TimeoutError, match="mine"):
            cs.map_chunks(_own_timeout, [1], executor=pool, chunksize=1,
                          timeout=30)


def _own_timeout(_item):
    raise TimeoutError("mine")


def test_timeout_cancels_and_raises():
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=1)
    try:
        start = time.perf_counter()
        with pytest.raises(TimeoutError, match=r"timeout passed with [23] of "
                           r"3 task\(s\) not finished on the executor "
                           r"\(ThreadPoolExecutor"):
            cs.design_sweep(nap, [0.5, 0.5, 0.5], executor=pool,
                            chunksize=1, timeout=0.2)
        assert time.perf_counter() - start < 0.45
    finally:
        pool.shutdown(wait=True)


def test_timeout_in_a_serial_run_is_checked_between_items():
    with pytest.raises(TimeoutError, match="item"):
        cs.map_chunks(nap, [0.05] * 10, timeout=0.1)
    assert cs.map_chunks(abs, [-1, 2], timeout=10) == [1, 2]


@pytest.mark.parametrize("timeout, error", [
    (0, ValueError), (-1.0, ValueError), (float("nan"), ValueError),
    (float("inf"), ValueError), ("1", TypeError), (True, TypeError),
    (2 ** 1100, ValueError)])
def test_bad_timeout(timeout, error):
    with pytest.raises(error, match="timeout"):
        cs.design_sweep(abs, [1], timeout=timeout)


# -- Dask: a real cluster ------------------------------------------------------
@pytest.fixture
def dask_client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False,
            dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        yield cluster, client


def test_dask_with_every_worker_killed(dask_client):
    cluster, client = dask_client
    executor = client.get_executor()
    assert cs.map_chunks(abs, [-1, 2], executor=executor,
                         chunksize=1) == [1, 2]
    cluster.scale(0)
    deadline = time.perf_counter() + 10
    while client.nthreads() and time.perf_counter() < deadline:
        time.sleep(0.02)
    assert not client.nthreads()
    # Tasks that no worker will run: the timeout ends the wait.
    start = time.perf_counter()
    with pytest.raises(TimeoutError, match=r"3 of 3 task\(s\) not finished "
                                           r"on the executor \(ClientExecutor"):
        cs.design_sweep(abs, [-1, 2, -3], executor=executor, chunksize=1,
                        timeout=0.5)
    assert time.perf_counter() - start < 5
    # With automatic chunks this process computes what the dead cluster
    # does not: the right answer, and a warning that it was slower.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cs.ShaperWarning)
        out = cs.design_sweep(nap, [0.02] * 12, executor=executor, timeout=30)
    assert out == [0.02] * 12


def test_dask_closed_client(dask_client):
    _, client = dask_client
    executor = client.get_executor()
    client.close()
    for chunksize in (1, None):
        with pytest.raises(RuntimeError, match=r"the executor \(ClientExecutor"
                           r" .*cannot take tasks: .*ClosedClientError"):
            cs.design_sweep(nap, [0.02] * 8, executor=executor,
                            chunksize=chunksize)


@pytest.mark.slow
def test_dask_worker_processes_get_the_callers_defaults():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True,
            host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        executor = client.get_executor()
        ct.set_defaults("shapers", vtol=0.01)
        out = cs.design_sweep(ei_design, [3.0, 4.0], executor=executor,
                              chunksize=1, timeout=120)
        # The worker's own defaults are the library's again.
        back = client.submit(vtol_default, 0, pure=False).result()
    np.testing.assert_allclose(out, [(0.01, 1.01 / 4)] * 2, rtol=1e-12)
    assert back == 0.05


@fuzz_settings(max_examples=60)
@given(timeout=st.one_of(
    st.none(), st.floats(), st.sampled_from([1e-300, 5e-324, 1e-9]),
    st.integers(-10, 10 ** 30), st.booleans(),
    st.text(max_size=3), st.complex_numbers(), st.lists(st.floats(),
                                                       max_size=2)))
def test_any_timeout_runs_or_is_refused_by_name(timeout):
    try:
        out = cs.map_chunks(abs, [-1, 2, -3], timeout=timeout)
    except (ValueError, TypeError) as err:
        assert str(err).startswith("timeout ")
        return
    except TimeoutError:
        # A positive timeout too short for three calls.
        assert 0 < timeout < 1
        return
    assert out == [1, 2, 3]
