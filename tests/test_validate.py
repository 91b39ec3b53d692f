"""The shared argument checks of control_shapers._validate: one wording
for every caller, the argument named."""

import numpy as np
import pytest

from control_shapers import _validate


def test_real_array_accepts_real_numbers_of_any_shape():
    out = _validate.real_array([[1, 2], [3, 4.5]], "x")
    assert out.dtype == float and out.shape == (2, 2)
    np.testing.assert_array_equal(out, [[1.0, 2.0], [3.0, 4.5]])
    assert _validate.real_array(np.int8(3), "x") == 3.0
    assert _validate.real_array([np.nan], "x").shape == (1,)


@pytest.mark.parametrize("value, error, match", [
    (["1", "2"], TypeError, "x must be an array of real numbers, got dtype"),
    ([1j], TypeError, "x must be an array of real numbers"),
    ([object()], TypeError, "x must be an array of real numbers"),
    ([True, 1.0], TypeError, "x must be real numbers, not booleans"),
    (np.array([True]), TypeError, "x must be real numbers, not booleans"),
    ([[1.0], [2.0, 3.0]], ValueError, "x must be a rectangular array"),
])
def test_real_array_refuses(value, error, match):
    with pytest.raises(error, match=match):
        _validate.real_array(value, "x")


def test_real_array_finite():
    with pytest.raises(ValueError, match="x must be finite"):
        _validate.real_array([1.0, np.inf], "x", finite=True)


def test_boolean():
    assert _validate.boolean(np.bool_(True), "flag") is True
    assert _validate.boolean(False, "flag") is False
    for value in ("no", 0, None):
        with pytest.raises(TypeError, match="flag must be True or False"):
            _validate.boolean(value, "flag")


def test_channel():
    assert _validate.channel("y[1]", ["y[0]", "y[1]"], "output") == 1
    assert _validate.channel(0, ["y[0]"], "output") == 0
    with pytest.raises(ValueError, match="output 'z' not in"):
        _validate.channel("z", ["y[0]"], "output")
    with pytest.raises(ValueError, match="output must be < 1"):
        _validate.channel(1, ["y[0]"], "output")
    with pytest.raises(TypeError, match="output must be an integer"):
        _validate.channel(1.5, ["y[0]"], "output")
