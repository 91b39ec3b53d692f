"""Shared test setup: headless plots, deterministic hypothesis, the
shared test helpers (``reference``, ``fuzzlib``, ``threadlib``,
``example_plants``) importable from every test folder, and the
``two_threads`` fixture."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib  # noqa: E402

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
import threadpoolctl  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402
from threadlib import blas_threads  # noqa: E402

import control_shapers as cs  # noqa: E402

settings.register_profile(
    "ci", derandomize=True, deadline=None, max_examples=60,
    suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci")


@pytest.fixture(autouse=True)
def _restore_defaults():
    """Every test starts from the package defaults and closes its figures."""
    yield
    cs.reset_defaults()
    plt.close("all")


@pytest.fixture
def two_threads():
    """BLAS at 2 threads for the test (the suite runs with 1)."""
    if not blas_threads():
        pytest.skip("no BLAS library that threadpoolctl can control")
    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        yield blas_threads()


def pytest_collection_modifyitems(items):
    """Mark the fuzz and attack modules ``fuzz``, wherever they are, so
    that ``python -m pytest -m fuzz`` runs them together."""
    for item in items:
        if item.path.name.startswith(("test_fuzz_", "test_attack_")):
            item.add_marker(pytest.mark.fuzz)
