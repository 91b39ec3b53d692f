"""Warnings of control_shapers.

Errors are python-control's and Python's own (``ValueError``,
``TypeError``, ``ct.ControlArgument``, ``ct.ControlDimension``,
``ct.ControlMIMONotImplemented``); only numerical caveats get their own
types, so that users can filter them.
"""

import sys
import warnings

__all__ = ["ShaperWarning", "RoundingWarning", "ConvergenceWarning"]


class ShaperWarning(UserWarning):
    """Base class of the numerical caveats raised by control_shapers."""


class RoundingWarning(ShaperWarning):
    """Impulse times were moved to a sample grid, which changes the filter."""


class ConvergenceWarning(ShaperWarning):
    """An optimizer or a nonlinear solve did not converge."""


def _warn(message, category):
    """Warn at the user's line: the first frame outside this package, so
    that the location is right however deep the call (decorators and
    helpers included)."""
    frame, level = sys._getframe(1), 2
    while frame is not None and frame.f_globals.get(
            "__name__", "").partition(".")[0] == "control_shapers":
        frame, level = frame.f_back, level + 1
    warnings.warn(message, category, stacklevel=level)
