"""The designers solve with one BLAS thread and restore the caller's
setting: read from the thread counts threadpoolctl reports inside their
solves (not a timing test)."""

import numpy as np
from threadlib import blas_threads

import control_shapers as cs
from control_shapers import paper
from control_shapers.design import scheduled as _scheduled
from control_shapers.design import smoother as _smoother
from control_shapers.families import insensitive as _insensitive


def _spy(monkeypatch, module, name, seen):
    """Record the BLAS thread counts each time module.name is called."""
    inner = getattr(module, name)

    def spy(*args, **kwargs):
        seen.append(set(blas_threads()))
        return inner(*args, **kwargs)
    monkeypatch.setattr(module, name, spy)


def test_si_band_solves_with_one_thread(two_threads, monkeypatch):
    seen = []
    _spy(monkeypatch, _insensitive._shortest_lp, "shortest", seen)
    si = cs.SI((2.48, 3.50), 0.004, vtol=0.05)
    assert seen and all(s == {1} for s in seen)
    assert blas_threads() == two_threads
    w = np.linspace(2.48, 3.50, 2001)
    assert si.residual_vibration(w, 0.004).max() <= 0.05 * (1 + 1e-6)


def test_smoother_design_solves_with_one_thread(two_threads, monkeypatch):
    seen = []
    _spy(monkeypatch, _smoother, "_feasible", seen)
    result = cs.smoother_design((1.8, 2.2), vtol=0.05)
    assert result.success
    assert seen and all(s == {1} for s in seen)
    assert blas_threads() == two_threads


def test_scheduled_design_solves_with_one_thread(two_threads, monkeypatch):
    seen = []
    _spy(monkeypatch, _scheduled, "_design_cells", seen)
    result = cs.scheduled_design(paper.spring_mass_dashpot(), "k",
                                 vtol=0.05, num_cells=2)
    assert result.success
    assert seen and all(s == {1} for s in seen)
    assert blas_threads() == two_threads
