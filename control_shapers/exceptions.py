"""Warnings of control_shapers.

Errors are python-control's and Python's own (``ValueError``,
``TypeError``, ``ct.ControlArgument``, ``ct.ControlDimension``,
``ct.ControlMIMONotImplemented``); only numerical caveats get their own
types, so that users can filter them.
"""

__all__ = ["ShaperWarning", "RoundingWarning", "ConvergenceWarning"]


class ShaperWarning(UserWarning):
    """Base class of the numerical caveats raised by control_shapers."""


class RoundingWarning(ShaperWarning):
    """Impulse times were moved to a sample grid, which changes the filter."""


class ConvergenceWarning(ShaperWarning):
    """An optimizer or a nonlinear solve did not converge."""
