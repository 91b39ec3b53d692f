"""The paper's two examples and its printed numbers.

T. Singh, "Minimax Design of Robust Controllers for Flexible Systems",
J. Guidance, Control, and Dynamics.  Example A (Sec. VI.A) is the
spring-mass-dashpot ``m y'' + c y' + k y = k r`` with m = 1, c = 0.2 and
the stiffness k uncertain in [0.7, 1.3] (nominal 1); Example B (Sec. VI.B)
is the floating oscillator (two unit masses joined by a spring k in
[0.7, 1.3], force on mass 1, |u| <= 1, rest-to-rest from 0 to 1).

This module only holds the plants and the printed values; the reproduction
itself (``python -m control_shapers``) lives in :mod:`control_shapers.__main__`.
"""

import numpy as np

from .plant import MechanicalSystem, UncertainPlant

__all__ = ["spring_mass_dashpot", "floating_oscillator", "PRINTED"]


def spring_mass_dashpot(m=1.0, c=0.2, bounds=(0.7, 1.3), nominal=1.0):
    """Example A: ``m y'' + c y' + k y = k r`` with k uncertain (Eq. 34).

    Parameters
    ----------
    m : float
        Mass (kg).
    c : float
        Damping coefficient (N s/m).
    bounds : (float, float)
        Range of the stiffness k (N/m), Eq. 36.
    nominal : float
        Nominal stiffness (N/m).

    Returns
    -------
    UncertainPlant
        Vectorised over k; its residual energy is Eq. 38,
        ``sqrt(1/2 m y'^2 + 1/2 k (y - 1)^2)``.

    Examples
    --------
    >>> from control_shapers import paper
    >>> plant = paper.spring_mass_dashpot()
    >>> plant.names, plant.nominal
    (('k',), array([1.]))
    """
    return UncertainPlant(
        lambda k: MechanicalSystem(m, c, k, k, name="spring-mass-dashpot"),
        {"k": bounds}, nominal={"k": nominal}, vectorized=True)


def floating_oscillator(m1=1.0, m2=1.0, bounds=(0.7, 1.3), nominal=1.0,
                        target=1.0):
    """Example B: the floating oscillator of Eq. 44 with k uncertain.

    Two masses joined by a spring k; the force acts on mass 1; the target
    is rest at ``y1 = y2 = target``.  The residual energy is Eq. 16,
    ``sqrt(1/2 y'^T M y' + 1/2 (y - y_f)^T K (y - y_f) + 1/2 (y1 -
    target)^2)``: a unit virtual spring on mass 1 makes it positive
    definite.

    Parameters
    ----------
    m1, m2 : float
        Masses (kg).
    bounds : (float, float)
        Range of the stiffness k (N/m), Eq. 48.
    nominal : float
        Nominal stiffness (N/m).
    target : float
        Final position of both masses (m).

    Returns
    -------
    UncertainPlant
        Vectorised over k.
    """
    def build(k):
        k = np.asarray(k, dtype=float)
        K = np.stack([np.stack([k, -k], -1), np.stack([-k, k], -1)], -2)
        return MechanicalSystem(np.diag([m1, m2]), np.zeros((2, 2)), K,
                                [1.0, 0.0], target=[target, target],
                                virtual_spring=[1.0, 0.0],
                                name="floating oscillator")
    return UncertainPlant(build, {"k": bounds}, nominal={"k": nominal},
                          vectorized=True)


#: The paper's printed filters (amplitudes, delays in s) and bang-bang
#: switch times (s, the last one is the final time).
PRINTED = {
    "eq39": ([0.5783, 0.4217], [0.0, 3.1574]),
    "eq40": ([0.3344, 0.4877, 0.1788], [0.0, 3.1574, 6.3148]),
    "eq41": ([0.3452, 0.4730, 0.1818], [0.0, 3.1703, 6.2060]),
    "eq43": ([0.2052, 0.4141, 0.3015, 0.07924],
             [0.0, 3.1652, 6.3304, 9.4956]),
    "eq50": [1.0027, 2.1089, 3.2151, 4.2178],
    "eq51": [0.9430, 2.0571, 3.1713, 4.1143],
    "eq52": [0.7181, 1.6715, 2.9526, 4.2370, 5.1851, 5.8944],
    "eq53": [0.7256, 1.6909, 2.9595, 4.2281, 5.1934, 5.9190],
    # Table 1: convergence time (s) of the closed form and of numerical
    # integration, and floating-point operations.
    "table1": {"closed_form": (1.3071, 687148),
               "simulation": (37.8023, 5665488)},
}
