"""BLAS thread counts as threadpoolctl reports them, shared by the tests
of ``single_blas_thread`` and of the designers that use it (the fixture
``two_threads`` is in ``tests/conftest.py``)."""

import threadpoolctl


def blas_threads():
    """The thread count of every BLAS library threadpoolctl controls."""
    return [info["num_threads"] for info in threadpoolctl.threadpool_info()
            if info["user_api"] == "blas"]
