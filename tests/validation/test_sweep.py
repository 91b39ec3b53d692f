"""Design sweeps and Monte Carlo studies on executors, Dask included."""

import concurrent.futures
import os
import threading
import time
import warnings

import numpy as np
import pytest

import control_shapers as cs


def crane(length, spread=0.1, g=9.81):
    """Pendulum crane with its cable length uncertain by +-spread."""
    def build(L):
        # theta'' + (g / L) theta = (g / L) r: unit static gain.
        w2 = g / np.asarray(L, dtype=float)
        return cs.MechanicalSystem(1.0, 0.0, w2, w2)
    return cs.UncertainPlant(build, {"L": (length * (1 - spread),
                                           length * (1 + spread))},
                             nominal={"L": length}, vectorized=True)


def crane_design(length):
    """Minimax filter for one cable length (module level: picklable)."""
    return cs.minimax_design(crane(length), grid=11).shaper


LENGTHS = [2.0, 3.5, 5.0, 8.0, 12.0]


@pytest.fixture(scope="module")
def serial():
    return cs.design_sweep(crane_design, LENGTHS)


def test_sweep_designs_each_point(serial):
    assert len(serial) == len(LENGTHS)
    for length, shaper in zip(LENGTHS, serial):
        plant = crane(length)
        worst = cs.worst_case(
            plant, lambda p, plant=plant, shaper=shaper: cs.residual_energy(
                plant, shaper, p))[0]
        zvd = cs.ZVD(np.sqrt(9.81 / length))
        worst_zvd = cs.worst_case(
            plant, lambda p, plant=plant, zvd=zvd: cs.residual_energy(
                plant, zvd, p))[0]
        assert worst < worst_zvd


@pytest.mark.parametrize("kind", ["thread", "process"])
@pytest.mark.parametrize("chunksize", [1, 2])
def test_executors_give_serial_numbers(serial, kind, chunksize):
    pool = (concurrent.futures.ThreadPoolExecutor if kind == "thread" else
            concurrent.futures.ProcessPoolExecutor)
    with pool(max_workers=2) as executor:
        parallel = cs.design_sweep(crane_design, LENGTHS, executor=executor,
                                   chunksize=chunksize)
    for a, b in zip(parallel, serial):
        np.testing.assert_array_equal(a.amplitudes, b.amplitudes)
        np.testing.assert_array_equal(a.times, b.times)


@pytest.mark.slow
def test_dask_cluster_on_loopback(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                  processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        executor = client.get_executor()
        with warnings.catch_warnings():
            # Fresh workers import the package on their first task: this
            # short sweep can be slower than serial, and says so.
            warnings.simplefilter("ignore", cs.ShaperWarning)
            parallel = cs.design_sweep(crane_design, LENGTHS,
                                       executor=executor)
            # Closures travel too: Dask pickles them with cloudpickle.
            durations = cs.design_sweep(lambda L: cs.ZV(np.sqrt(9.81 / L)),
                                        LENGTHS, executor=executor)
    # Dask workers limit BLAS threads, which can change the floating-point
    # summation order: equal to the optimizer's tolerance, not bitwise.
    for a, b in zip(parallel, serial):
        assert a.allclose(b, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose([s.duration for s in durations],
                               [np.pi / np.sqrt(9.81 / L) for L in LENGTHS])


def test_sweep_errors():
    with pytest.raises(TypeError, match="design must be callable"):
        cs.design_sweep(None, LENGTHS)
    with pytest.raises(TypeError, match="points must be an iterable"):
        cs.design_sweep(crane_design, 3.0)
    with pytest.raises(TypeError, match="executor must be"):
        cs.design_sweep(crane_design, LENGTHS, executor=object())
    with pytest.raises(ValueError, match="chunksize must be >= 1"):
        cs.design_sweep(crane_design, LENGTHS, chunksize=0)


# -- automatic chunking: work sharing and the slower-than-serial warning -----

def spin(item, seconds=0.002):
    """`item` squared after `seconds` of this thread's CPU time."""
    start = time.thread_time()
    while time.thread_time() - start < seconds:
        pass
    return item * item


ITEMS = list(range(40))
SQUARES = [i * i for i in ITEMS]


class FakeClock:
    """Wall and thread-CPU clocks that only the test's work advances."""

    def __init__(self):
        self.wall = self.cpu = 0.0
        self.perf_counter = lambda: self.wall
        self.thread_time = lambda: self.cpu


class SyncExecutor(concurrent.futures.Executor):
    """Runs each task when it is submitted, then sets the wall clock to
    `item_wall` s per item of its chunk after the submission: a pool whose
    items take that long (in parallel, or waiting), whatever their CPU."""

    def __init__(self, clock, item_wall):
        self.clock, self.item_wall, self._max_workers = clock, item_wall, 2
        self.chunks = []

    def submit(self, fn, /, *args, **kwargs):
        self.chunks.append(len(args[1]))
        wall = self.clock.wall
        future = concurrent.futures.Future()
        future.set_result(fn(*args, **kwargs))
        self.clock.wall = wall + self.item_wall * len(args[1])
        return future


class LocalSyncExecutor(SyncExecutor, concurrent.futures.ThreadPoolExecutor):
    """A SyncExecutor that says it is a pool of a thread per core."""

    def __init__(self, clock, item_wall):
        super().__init__(clock, item_wall)
        self._max_workers = os.cpu_count() or 1


def fake_sweep(monkeypatch, executor_wall, first_cpu, cpu=0.01, load=2.0,
               first_load=None, local=False):
    """map_chunks on fake clocks: items cost `cpu` s of CPU (the first
    `first_cpu`) at `load` s of wall time per CPU second (the first at
    `first_load`, default `load`), and the executor takes `executor_wall`
    s for the 39 items after the first."""
    clock = FakeClock()
    monkeypatch.setattr(cs.validation.sweep, "time", clock)

    def design(item):
        seconds = first_cpu if item == 0 else cpu
        clock.cpu += seconds
        clock.wall += seconds * ((first_load or load) if item == 0 else load)
        return item * item

    executor = (LocalSyncExecutor if local else SyncExecutor)(
        clock, executor_wall / (len(ITEMS) - 1))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = cs.map_chunks(design, ITEMS, executor=executor)
    assert out == SQUARES
    return [w for w in caught if issubclass(w.category, cs.ShaperWarning)]


@pytest.mark.parametrize("first_cpu", [0.01, 0.03])
def test_warning_from_cpu_time_at_the_lone_ratio(monkeypatch, first_cpu):
    # 39 more items of 10 ms CPU at the first item's 2 s wall per CPU
    # second: serially 0.78 s after the first item.  An executor that took
    # 0.6 s beat it, although slower than the 0.39 s of CPU; 1 s did not,
    # whatever the first item cost (0.03 s of CPU: its wall time times the
    # items would say 2.3 s).
    first = 2.0 * first_cpu
    assert not fake_sweep(monkeypatch, 0.6, first_cpu)
    slow = fake_sweep(monkeypatch, 1.0, first_cpu)
    assert len(slow) == 1
    message = str(slow[0].message)
    assert f"the executor took {first + 1.0:.3g} s for 40 items" in message
    assert f"against about {first + 0.78:.3g} s serially" in message
    # On a quiet machine (1 s wall per CPU second) serially 0.39 s.
    assert len(fake_sweep(monkeypatch, 0.6, first_cpu, load=1.0)) == 1
    assert not fake_sweep(monkeypatch, 0.3, first_cpu, load=1.0)


def test_warning_from_the_lowest_ratio(monkeypatch):
    # The first item was unlucky (3 s wall per CPU second); the workers
    # of a local pool that fills the cores saw 1.5: serially 0.03 s, then
    # 0.585 s.
    kw = dict(first_cpu=0.01, load=1.5, first_load=3.0, local=True)
    assert not fake_sweep(monkeypatch, 0.6, **kw)
    slow = fake_sweep(monkeypatch, 0.8, **kw)
    assert "against about 0.615 s serially" in str(slow[0].message)
    assert "this process standing by; 0 chunk(s)" in str(slow[0].message)
    # A remote executor's ratio tells nothing of this machine: 1.2 s.
    kw["local"] = False
    assert not fake_sweep(monkeypatch, 1.2, **kw)
    assert len(fake_sweep(monkeypatch, 1.4, **kw)) == 1


def test_chunks_with_and_without_this_process(monkeypatch):
    # 39 items of 10 ms after the first, 2 cores: two chunks per worker.
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    clock = FakeClock()
    monkeypatch.setattr(cs.validation.sweep, "time", clock)

    def design(item):
        clock.cpu += 0.01
        clock.wall += 0.01
        return item * item
    # Remote workers: this process is the third worker.
    remote = SyncExecutor(clock, 0.005)
    assert cs.map_chunks(design, ITEMS, executor=remote) == SQUARES
    assert remote.chunks == [7, 7, 7, 7, 7, 4]
    # A local pool of a worker per core: this process stands by.
    local = LocalSyncExecutor(clock, 0.005)
    assert local._max_workers == 2
    assert cs.map_chunks(design, ITEMS, executor=local) == SQUARES
    assert local.chunks == [10, 10, 10, 9]


def test_stalled_remote_executor_cannot_stall_the_run():
    class Stalled(concurrent.futures.Executor):     # never runs anything
        _max_workers = 4

        def submit(self, fn, /, *args, **kwargs):
            return concurrent.futures.Future()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cs.ShaperWarning)
        assert cs.map_chunks(spin, ITEMS, executor=Stalled()) == SQUARES


def test_stand_by_takes_over_from_a_busy_local_pool():
    # A local pool with a worker per core stands this process by; with
    # every worker busy elsewhere it falls behind the serial pace, and
    # this process computes (and cancels) every chunk itself.
    cores = os.cpu_count() or 1
    release = threading.Event()
    threads = set()
    # Without the take-over the pool would run the chunks after this.
    timer = threading.Timer(10.0, release.set)
    timer.start()

    def record(item):
        threads.add(threading.current_thread().name)
        return spin(item)
    with concurrent.futures.ThreadPoolExecutor(cores) as pool:
        busy = [pool.submit(release.wait) for _ in range(cores)]
        try:
            assert cs.validation.sweep._is_local(pool)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", cs.ShaperWarning)
                out = cs.map_chunks(record, ITEMS, executor=pool)
        finally:
            release.set()
            timer.cancel()
        concurrent.futures.wait(busy)
    assert out == SQUARES
    assert threads == {threading.current_thread().name}


@pytest.mark.parametrize("workers", [1, 2, 4])
def test_shared_work_in_order(workers):
    # Stand-by when the pool fills the cores, else this process helps.
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", cs.ShaperWarning)
            assert cs.map_chunks(spin, ITEMS, executor=pool,
                                 seconds=0.001) == SQUARES
            assert cs.map_chunks(spin, ITEMS[:3], executor=pool) == \
                SQUARES[:3]


def fails_at_7(item):
    if item == 7:
        raise ValueError("item 7")
    return spin(item)


@pytest.mark.parametrize("workers", [1, 4])
def test_errors_propagate(workers):
    # From a chunk computed here or by the pool, as in the serial run.
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        for items in (ITEMS, ITEMS[::-1]):
            with pytest.raises(ValueError, match="item 7"):
                cs.map_chunks(fails_at_7, items, executor=pool)


def test_local_executors():
    is_local = cs.validation.sweep._is_local
    assert is_local(concurrent.futures.ThreadPoolExecutor(1))
    assert not is_local(SyncExecutor(FakeClock(), 0.0))

    class Client:
        def __init__(self, *hosts):
            self.hosts = hosts

        def scheduler_info(self):
            return {"workers": {f"tcp://{h}:1": {"host": h}
                                for h in self.hosts}}

    class DaskLike(concurrent.futures.Executor):
        def __init__(self, client):
            self._client = client
    assert is_local(DaskLike(Client("127.0.0.1", "localhost")))
    assert not is_local(DaskLike(Client("127.0.0.1", "10.1.2.3")))
    assert not is_local(DaskLike(Client()))
