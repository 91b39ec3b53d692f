"""single_blas_thread: one BLAS thread inside, the previous setting after.

Not a timing test: it reads the thread counts threadpoolctl reports.
"""

import threading

import numpy as np
import pytest
from threadlib import blas_threads

import control_shapers as cs
from control_shapers import _threads
from control_shapers import identify as _identify
from control_shapers._threads import single_blas_thread
from control_shapers.design import minimax as _minimax
from control_shapers.identify import estimate_modes


def test_context_manager_limits_and_restores(two_threads):
    before = two_threads
    with single_blas_thread():
        assert set(blas_threads()) == {1}
        with single_blas_thread():            # nested: still one
            assert set(blas_threads()) == {1}
        assert set(blas_threads()) == {1}
    assert blas_threads() == before
    assert _threads._state["depth"] == 0


def test_decorator_limits_restores_and_keeps_signature(two_threads):
    seen = []

    @single_blas_thread
    def probe(a, *, b=2):
        """Doc."""
        seen.append(blas_threads())
        return a + b

    assert probe(1, b=3) == 4
    assert set(seen[0]) == {1}
    assert blas_threads() == two_threads
    assert probe.__doc__ == "Doc." and probe.__name__ == "probe"


def test_restored_after_exception(two_threads):
    @single_blas_thread
    def fails():
        assert set(blas_threads()) == {1}
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        fails()
    assert blas_threads() == two_threads
    assert _threads._state["depth"] == 0


def test_concurrent_threads_restore_once(two_threads):
    barrier = threading.Barrier(4)
    inside = []

    def work():
        with single_blas_thread():
            barrier.wait(timeout=10)
            inside.append(set(blas_threads()))
            barrier.wait(timeout=10)

    # The main thread enters first (OpenBLAS started with one thread
    # ignores a worker thread's setting); the workers nest inside it, and
    # leave before it: the count must not restore early.
    workers = [threading.Thread(target=work) for _ in range(4)]
    with single_blas_thread():
        for w in workers:
            w.start()
        for w in workers:
            w.join()
        assert _threads._state["depth"] == 1
        assert set(blas_threads()) == {1}
    assert inside == [{1}] * 4
    assert blas_threads() == two_threads


def test_public_entry_points_run_with_one_thread(two_threads, monkeypatch):
    """estimate_modes and a designer call their cores with one thread."""
    seen = []
    real = _identify._estimate_time

    def spy(*args, **kwargs):
        seen.append(blas_threads())
        return real(*args, **kwargs)

    monkeypatch.setattr(_identify, "_estimate_time", spy)
    t = np.arange(0.0, 20.0, 0.025)
    y = 1 - np.exp(-0.04 * t) * np.cos(2 * t)
    estimate_modes((t, y, np.ones_like(t)))
    assert seen and set(seen[0]) == {1}
    assert blas_threads() == two_threads
    assert hasattr(_minimax.minimax_design, "__wrapped__")


def test_warnings_point_at_the_callers_line():
    # The decorator adds a frame; the package's warnings still name the
    # user's line (the first frame outside the package).
    plant = cs.MechanicalSystem(1.0, 0.05, 4.0, 1.0)
    with pytest.warns(cs.ShaperWarning) as record:
        cs.tolerance_design(plant, vtol=0.05)
    assert {w.filename for w in record} == {__file__}
    with pytest.warns(cs.RoundingWarning) as record:
        cs.shaped_response(plant, cs.ZV(2.0), np.arange(0, 5, 0.01))
    assert {w.filename for w in record} == {__file__}
