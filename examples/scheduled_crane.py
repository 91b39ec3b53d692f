"""A crane that hoists its load during the move (docs: Scheduled shaping).

The trolley follows a velocity command through a servo (time constant
0.05 s); the rope length L goes from 0.8 m to 1.6 m during a 6 s move,
so the pendulum's undamped natural frequency sqrt(g / L) falls from 3.5
to 2.5 rad/s.  Designs a scheduled shaper over L (6 cells, V <= 3 % in
each, with 1 cm of error on the measured length), one robust SI over the
whole range and the ZV of the nominal length, then simulates the
hoisting crane with shaped_response (the frozen plant of each sample,
exact) and prints the residual swing of each.  Writes the swing angles
and the shaped commands.
"""

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)
g, tau, dt = 9.81, 0.05, 0.01


def crane(L):
    """States (trolley velocity, swing angle, its rate); input the
    velocity command; output the swing angle (rad)."""
    A = [[-1 / tau, 0, 0], [0, 0, 1], [1 / (tau * L), -g / L, 0]]
    B = [[1 / tau], [0], [-1 / (tau * L)]]
    return ct.ss(A, B, [[0, 1, 0]], 0, name="crane")


plant = cs.UncertainPlant(crane, {"L": (0.8, 1.6)})
result = cs.scheduled_design(plant, "L", vtol=0.03, num_cells=6,
                             s_error=0.01)
print(result.message)
print("cell edges (m):", np.round(result.shaper.edges, 3))
print("cell durations (s):", np.round(result.durations, 3))
# On the controller's grid (each cell's zero at its design mode kept).
scheduled = cs.ScheduledShaper(
    result.shaper.edges, [s.digitize(dt) for s in result.shaper.shapers],
    name="scheduled")
si = cs.tolerance_design(plant, vtol=0.05).shaper.digitize(dt)
zv = cs.ZV(np.sqrt(g / 1.2), name="ZV (1.2 m)").digitize(dt)
print(f"longest delay: scheduled {scheduled.duration:.2f} s, "
      f"SI {si.duration:.2f} s, ZV {zv.duration:.2f} s")

t = np.arange(0.0, 14.0, dt)
command = np.where(t < 6.0, 1.0, 0.0)              # 1 m/s for 6 s
length = 0.8 + 0.8 * (1 - np.cos(np.pi * np.clip(t / 6.0, 0, 1))) / 2
after = t > 6.0 + 2.8          # after the shapers and the servo's transient

fig, (ax_swing, ax_command) = plt.subplots(2, 1, sharex=True,
                                           figsize=(8, 6),
                                           layout="constrained")
bare = cs.shaped_response(crane, cs.Shaper([1.0], [0.0]), t, command,
                          schedule=length)
ax_swing.plot(t, np.degrees(bare.outputs), color="0.7", label="unshaped",
              **cs.line_style(0))
print(f"{'unshaped':>12}: residual swing "
      f"{np.degrees(np.abs(np.asarray(bare.outputs)[after]).max()):.3f} deg")
# Line styles as well as colours, so the curves read in grey.
for k, shaper in enumerate((zv, si, scheduled), start=1):
    resp = cs.shaped_response(crane, shaper, t, command, schedule=length)
    swing = np.abs(np.asarray(resp.outputs)[after]).max()
    print(f"{shaper.name:>12}: residual swing {np.degrees(swing):.3f} deg")
    ax_swing.plot(t, np.degrees(resp.outputs), label=shaper.name,
                  **cs.line_style(k))
    ax_command.plot(t, np.asarray(resp.inputs).reshape(-1),
                    label=shaper.name, **cs.line_style(k))

# The controller's filter gives the same command, sample by sample.
stream = cs.ScheduledStreamingShaper(scheduled, dt)
streamed = [stream.step(u, s) for u, s in zip(command, length)]
assert np.array_equal(streamed, scheduled.shape(t, command, length))

ax_swing.set_ylabel("Swing angle [deg]")
# Beside the axes: the swings fill the whole panel.
ax_swing.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
ax_swing.set_title("Crane hoisting its load from 0.8 m to 1.6 m during "
                   "the move")
ax_command.set_ylabel("Velocity command [m/s]")
ax_command.set_title("The shaped commands")
ax_command.set_xlabel("Time [s]")
save(fig, out, "scheduled_crane.png")
