"""Your own python-control plant: a PID-closed motor with a flexible load.

A motor (inertia Jm) drives a load (Jl) through a shaft of stiffness k,
uncertain by +-30 %.  A PID with a derivative filter closes the loop on the
motor angle (through ``ct.interconnect``); the output is the load angle.
The closed loop has a well-damped servo pair (the intended motion) and a
lightly damped flexible mode that rings after every move.  The default
residual of a state-space plant measures the modes that ring (modal
projection onto the lightly damped modes), so the default minimax design
targets the flexible mode; ZVD on the nominal flexible mode is the
comparison, and ``cs.shaped_response`` (a ``ct.forced_response``) checks
the closed-form residual.
"""

import control as ct
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

Jm, Jl, c = 0.05, 0.01, 0.002     # kg m^2, kg m^2, N m s/rad
K_NOM = 25.0                      # shaft stiffness, N m/rad


def motor_load(k):
    """Motor and load inertias on a shaft; input torque, outputs angles."""
    A = [[0, 0, 1, 0], [0, 0, 0, 1],
         [-k / Jm, k / Jm, -c / Jm, c / Jm],
         [k / Jl, -k / Jl, c / Jl, -c / Jl]]
    return ct.ss(A, [[0], [0], [1 / Jm], [0]], [[1, 0, 0, 0], [0, 1, 0, 0]],
                 0, inputs="tau", outputs=["theta_m", "theta_l"],
                 name="motor_load")


# PID on the motor angle: crossover about 10 rad/s, derivative filter at
# 200 rad/s (tuned for the rigid inertia Jm + Jl).
s = ct.tf("s")
J, wc = Jm + Jl, 10.0
pid = ct.ss(J * wc ** 2 + J * wc ** 3 / 10 / s
            + 2 * 0.7 * wc * J * s / (s / 200 + 1),
            inputs="e", outputs="tau", name="pid")
error = ct.summing_junction(["r", "-theta_m"], "e", name="error")


def closed_loop(k):
    """Reference -> load angle, for shaft stiffness k (a StateSpace)."""
    return ct.interconnect([motor_load(k), pid, error], inputs="r",
                           outputs="theta_l", name="closed_loop")


plant = cs.UncertainPlant(closed_loop, {"k": (0.7 * K_NOM, 1.3 * K_NOM)},
                          nominal={"k": K_NOM})
nominal = plant.plant()
for w, z in sorted(set(zip(*(a.round(4) for a in
                             ct.damp(nominal, doprint=False)[:2])))):
    print(f"closed-loop pole: wn {w:8.3f} rad/s, zeta {z:.3f}")
wn, zeta = cs.ringing_modes(nominal)          # the flexible mode only
print(f"ringing mode: wn {wn[0]:.2f} rad/s, zeta {zeta[0]:.3f}")

result = cs.minimax_design(plant)   # 3 impulses from ZV x ZV of that mode
zvd = cs.ZVD.from_plant(nominal, mode="least_damped")

# Judge both by the residual vibration ratio of the flexible mode of every
# plant sample (mode 1: the servo pair is mode 0 by frequency).
box = plant.grid(201)
for shaper in (zvd, result.shaper):
    V = cs.mode_residual_vibration(plant, shaper, box, mode=1)
    print(f"{shaper.name}: duration {shaper.duration:.4f} s, worst V "
          f"{100 * V.max():.2f} % (k = {box[np.argmax(V), 0]:.2f} N m/rad)")

# Check the closed form by simulation (ZOH on a grid holding every impulse
# time) at the softest shaft, where ZVD is worst: the state at the end of
# the shaped move matches terminal_state.
k_soft = {"k": 0.7 * K_NOM}
worst = plant.plant(k_soft)
dt = result.shaper.duration / 400
shaper = result.shaper.digitize(dt)
timepts = np.arange(0, 1.5, dt)
resp = cs.shaped_response(worst, shaper, timepts, return_x=True)
i_end = int(round(shaper.duration / dt))
x_sim = resp.states[:, i_end]
x_closed = cs.terminal_state(worst, shaper)
print("terminal state, simulation vs closed form: max difference "
      f"{np.abs(x_sim - x_closed).max():.2e}")

responses = [cs.shaped_response(worst, sh.digitize(dt), timepts)
             for sh in (cs.Shaper([1.0], [0.0], name="unshaped"), zvd,
                        result.shaper)]
cplt = cs.shaped_response_plot(
    responses, title="Closed loop: load angle at the softest shaft, k = "
    f"{k_soft['k']:.1f} N m/rad")
cplt.axes[0, 0].set_ylabel(r"Load angle $\theta_l$ [rad]")
cplt.axes[1, 0].set_ylabel("Reference r [rad]")
save(cplt, out, "closed_loop_response.png")
# The flexible mode's residual vibration over the box (mode 1 by frequency).
residual = cs.residual_response([zvd, result.shaper], plant, kind="vibration",
                                mode=1)
save(residual.plot(param_labels={"k": "shaft stiffness k [N m/rad]"},
                   title="Closed loop: residual vibration of the flexible "
                   "mode"), out, "closed_loop_residual.png")
