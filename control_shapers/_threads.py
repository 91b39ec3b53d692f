"""One BLAS thread inside the package's small-matrix loops.

The residual engine, the designers and the estimators run long loops of
small matrix products, factorisations and least-squares solves.  A
multi-threaded BLAS spends more time starting and synchronising its
threads on such matrices than computing, and threads oversubscribe the
cores when several processes share them: the default setting of OpenBLAS
made `estimate_modes` 7 times slower than one thread.  `single_blas_thread`
limits BLAS to one thread for the duration of a call and restores the
previous setting afterwards; nested and concurrent calls set the limit
once (a counter under a lock) and restore it when the last one leaves.
"""

import contextlib
import functools
import threading

import threadpoolctl

__all__ = []

_lock = threading.Lock()
_state = {"depth": 0, "limiter": None, "controller": None}


def _controller():
    # Inspecting the loaded libraries costs about a millisecond: once.
    if _state["controller"] is None:
        _state["controller"] = threadpoolctl.ThreadpoolController()
    return _state["controller"]


@contextlib.contextmanager
def _one_thread():
    with _lock:
        if _state["depth"] == 0:
            _state["limiter"] = _controller().limit(limits=1,
                                                     user_api="blas")
        _state["depth"] += 1
    try:
        yield
    finally:
        with _lock:
            _state["depth"] -= 1
            if _state["depth"] == 0:
                limiter, _state["limiter"] = _state["limiter"], None
                limiter.restore_original_limits()


def single_blas_thread(func=None):
    """Run `func` (a decorator) or a ``with`` block with one BLAS thread.

    ``@single_blas_thread`` on a function, or ``with single_blas_thread():``
    around a block.  The previous thread counts are restored on exit, also
    after an exception.
    """
    if func is None:
        return _one_thread()

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with _one_thread():
            return func(*args, **kwargs)
    return wrapper
