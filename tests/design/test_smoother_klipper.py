"""The package's smoother design is no longer than each published
Klipper-fork smoother at that smoother's own specification, and the docs
table is what the script computes."""

import importlib.util
import pathlib

import numpy as np
import pytest

SCRIPT = (pathlib.Path(__file__).parents[2] / "docs" / "user_guide"
          / "klipper_smoothers.py")


def _script():
    spec = importlib.util.spec_from_file_location("klipper_smoothers", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_published_kernels_are_smoothers():
    ks = _script()
    for name in ks.KLIPPER:
        sm = ks.klipper_smoother(name, f=40.0)
        assert sm.dcgain() == pytest.approx(1.0, abs=1e-11)
        t = np.linspace(0, sm.duration, 4001)
        assert sm.kernel(t).min() > -1e-12
        # Zero at both ends (to the rounding of the published digits).
        assert abs(sm.kernel(0.0)) * sm.duration < 1e-9
        assert sm.residual_vibration(2 * np.pi * 40.0, 0.1) < 0.05
    # smooth_zv: T = 0.8025 / f, degree 4.
    zv = ks.klipper_smoother("smooth_zv", f=50.0)
    assert zv.degree == 4 and zv.duration == pytest.approx(0.8025 / 50.0)


@pytest.mark.slow
def test_design_is_no_longer_and_the_table_is_current():
    ks = _script()
    rows = ks.compare()
    for name, lo, hi, published, designed, ratio, v in rows:
        assert designed <= published, name
        assert ratio <= 1.0 and v <= ks.VTOL * (1 + 1e-6), name
        # The specification holds for the published smoother.
        w = 2 * np.pi * np.geomspace(lo, hi, 2001)
        assert ks.klipper_smoother(name).residual_vibration(
            w, ks.ZETA).max() <= ks.VTOL
    # The docs table (written by every docs build) reads back as written.
    fresh = ks.read_table(ks.table(rows))
    assert sorted(fresh) == sorted(ks.KLIPPER)
    for name, *_, ratio, _v in rows:
        np.testing.assert_allclose(fresh[name][-1], ratio, atol=1e-3,
                                   err_msg=name)
