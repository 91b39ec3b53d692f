"""Plants shared by the design tests and ``benchmarks/bench_design.py``
(which runs this file's text in a fresh interpreter, so it imports only
NumPy, python-control and control_shapers).

* ``two_modes(p)``: the modes of tf(2 rad/s, 0.02) * tf(7 rad/s, 0.05)
  in modal form, both scaled by ``p`` (unit-DC modes, so that the energy
  of each mode is half its squared residual amplitude).
* ``pd_crane(L)``: a trolley under a PD position servo carrying a
  pendulum of length ``L`` (linearised), from the trolley reference to
  the load position: a well-damped servo pair (zeta about 0.66) and a
  lightly damped swing.
* ``smd3()``: the spring-mass-dashpot with k, c and m uncertain (an
  UncertainPlant, vectorised builder).
* ``closed_loop(k)``: a PID-closed motor with a flexible load of shaft
  stiffness ``k`` (``motor_load``, ``PID``, ``ERROR``), from the
  reference to the load angle.
"""

import control as ct
import numpy as np

import control_shapers as cs

W = np.array([2.0, 7.0])
Z = np.array([0.02, 0.05])


def two_modes(p):
    w = W * p
    return cs.MechanicalSystem(np.diag(1 / w ** 2), np.diag(2 * Z / w),
                               np.eye(2), [1, 1])


def pd_crane(L, g=9.81, m_t=5.0, m_p=1.0, kp=400.0, kd=60.0):
    M = np.array([[m_t + m_p, m_p * L], [m_p * L, m_p * L ** 2]])
    K = np.array([[kp, 0.0], [0.0, m_p * g * L]])
    C = np.array([[kd, 0.0], [0.0, 0.0]])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ K, -Mi @ C]])
    B = np.concatenate([np.zeros(2), Mi @ np.array([kp, 0.0])])[:, None]
    return ct.ss(A, B, [[1.0, L, 0.0, 0.0]], 0)


def smd3():
    def build(k, c, m):
        return cs.MechanicalSystem(m, c, k, k)
    return cs.UncertainPlant(build, {"k": (0.7, 1.3), "c": (0.15, 0.25),
                                     "m": (0.9, 1.1)},
                             nominal={"k": 1.0, "c": 0.2, "m": 1.0},
                             vectorized=True)


Jm, Jl, c = 0.05, 0.01, 0.002


def motor_load(k):
    A = [[0, 0, 1, 0], [0, 0, 0, 1],
         [-k / Jm, k / Jm, -c / Jm, c / Jm],
         [k / Jl, -k / Jl, c / Jl, -c / Jl]]
    return ct.ss(A, [[0], [0], [1 / Jm], [0]], [[1, 0, 0, 0], [0, 1, 0, 0]],
                 0, inputs="tau", outputs=["theta_m", "theta_l"])


_s = ct.tf("s")
_J, _WC = Jm + Jl, 10.0
PID = ct.ss(_J * _WC ** 2 + _J * _WC ** 3 / 10 / _s
            + 2 * 0.7 * _WC * _J * _s / (_s / 200 + 1),
            inputs="e", outputs="tau")
ERROR = ct.summing_junction(["r", "-theta_m"], "e")


def closed_loop(k):
    return ct.interconnect([motor_load(k), PID, ERROR], inputs="r",
                           outputs="theta_l")
