"""The immutable value types of the shapers layer (private).

:class:`~control_shapers.Shaper`, :class:`~control_shapers.Smoother` and
:class:`~control_shapers.BangBang` are values: their arrays are read-only
(and stay so through pickling and copying), two values of one kind are
equal when :meth:`allclose` holds at its default tolerances, and a value
is unhashable (equality within tolerance is not transitive).
"""

import numpy as np

from .. import _validate

__all__ = []


class _ValueType:
    """Pickling, equality and hashing of a value type; the class that
    names this mixin among its bases is the kind its values compare
    with (its subclasses compare with each other)."""

    __hash__ = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if _ValueType in cls.__bases__:
            cls._value_kind = cls

    # Pickle and copy restore the arrays writeable: the package's one
    # mechanism records which were read-only and freezes those only.
    __getstate__ = _validate.readonly_state
    __setstate__ = _validate.restore_readonly_state

    def _allclose(self, other, rtol, atol):
        """:meth:`allclose` of the arrays :meth:`_compared` returns: False
        for another kind or other shapes."""
        rtol = _validate.nonnegative(rtol, "rtol")
        atol = _validate.nonnegative(atol, "atol")
        if not isinstance(other, self._value_kind):
            return False
        return all(
            mine.shape == theirs.shape
            and np.allclose(mine, theirs, rtol=rtol, atol=atol)
            for mine, theirs in zip(self._compared(), other._compared()))

    def __eq__(self, other):
        if not isinstance(other, self._value_kind):
            return NotImplemented
        return self.allclose(other)
