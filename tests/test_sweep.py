"""Design sweeps and Monte Carlo studies on executors, Dask included."""

import concurrent.futures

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
        parallel = cs.design_sweep(crane_design, LENGTHS, executor=executor)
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
