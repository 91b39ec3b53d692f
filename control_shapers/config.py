"""Package defaults, kept in ``control.config.defaults`` under ``shapers.*``.

They are registered when control_shapers is imported, so that
``ct.set_defaults('shapers', grid=81)`` works as for python-control's own
modules; :func:`reset_defaults` restores them.

Defaults are process-wide, as python-control's are: a
``ct.set_defaults`` call changes them for every thread.  Each designer and
simulation reads the defaults it uses once, when the call starts, and
checks them then; a change made while a call runs (from another thread)
takes effect at the next call.
"""

import control as ct

__all__ = ["reset_defaults"]

_shapers_defaults = {
    # Tolerable residual vibration ratio of the EI family and SI shapers.
    "shapers.vtol": 0.05,
    # Largest number of impulses the SI shaper and the tolerance designs
    # try (SI stops at the first count that meets the tolerance, unless
    # one more impulse still shortens it).
    "shapers.max_impulses": 16,
    # Points of the uncertain-parameter grid of the minimax designers.
    "shapers.grid": 41,
    # Default bound on a minimax filter's duration, relative to one damped
    # period per ringing mode (or a given initial guess's duration).
    "shapers.duration_factor": 1.2,
    # Points of the fine grid that checks a design's worst case over the
    # whole box (every local maximum is then polished by a 1-D search).
    "shapers.check_grid": 1001,
    # Samples per shortest period in shaped_response's default time grid.
    "shapers.samples_per_period": 50,
    # Largest damping ratio of a mode that "rings" and counts in the
    # default residual of a state-space plant.  At zeta = 0.3 a mode loses
    # 86 % of its amplitude per period: above that it is part of the
    # transient (servo pairs are designed with zeta >= 0.4), below it is
    # residual vibration (structural modes have zeta of a few percent).
    "shapers.ring_zeta": 0.3,
    # Smallest share of the output's ringing a mode must have to ring by
    # the default rule: its unshaped step-response ringing amplitude times
    # the number of periods it rings (1 / zeta, zeta at least 1e-3),
    # relative to the largest candidate's.  A positive shaper leaves a
    # mode at most its unshaped ringing, so a mode under 0.1 % of the
    # dominant one leaves, however it is shaped, less than that (far
    # under the default vtol of 5 %): a Pade artefact (4e-4 on a crane
    # behind a 15th-order delay) or a pole nearly cancelled by a zero.
    # Select such a mode with modes= to shape it anyway.
    "shapers.ring_share": 1e-3,
}


def reset_defaults():
    """Restore the ``shapers.*`` entries of ``ct.config.defaults``.

    Examples
    --------
    >>> import control as ct
    >>> import control_shapers as cs
    >>> ct.set_defaults('shapers', grid=81)
    >>> cs.reset_defaults()
    >>> ct.config.defaults['shapers.grid']
    41
    """
    ct.config.defaults.update(_shapers_defaults)


def _get(key, value=None):
    """`value` if given, else the default ``shapers.<key>``."""
    return ct.config.defaults["shapers." + key] if value is None else value


reset_defaults()
