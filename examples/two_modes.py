"""Two modes with uncertain frequencies (docs: Minimax design, Several modes).

The plant has the modes of tf(2 rad/s, zeta 0.02) * tf(7 rad/s, zeta 0.05)
with both undamped natural frequencies scaled by p in [0.8, 1.2].  It is
built in modal form (a MechanicalSystem whose energy is half the sum of the
modes' squared residual amplitudes).  Compares

* the EI*EI cascade (an EI shaper on each nominal mode),
* the minimax filter with 7 impulses, no longer than 1.25 x EI*EI,
* the SI*SI cascade (an SI shaper on each mode's band), and
* the tolerance design: the shortest positive filter with V <= 5 % on both
  modes over the whole box (``tolerance_design``),

prints durations, worst residual energies and worst residual vibration per
mode, and checks the tolerance design with ``ct.forced_response`` at the
worst parameter.  Writes two_modes_residual.png and two_modes_profiles.png.
"""

import time

import control as ct
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)
W = np.array([2.0, 7.0])            # undamped natural frequencies, rad/s
Z = np.array([0.02, 0.05])


def build(p):
    """Both modes scaled by p; unit-DC modes: y_j''/w_j^2 + 2 z_j y_j'/w_j
    + y_j = r."""
    w = W * p
    return cs.MechanicalSystem(np.diag(1 / w ** 2), np.diag(2 * Z / w),
                               np.eye(2), [1, 1])


plant = cs.UncertainPlant(build, {"p": (0.8, 1.2)}, nominal={"p": 1.0})
ei = (cs.EI(W[0], Z[0]) * cs.EI(W[1], Z[1])).with_name("EI*EI")
si = (cs.SI((0.8 * W[0], 1.2 * W[0]), Z[0])
      * cs.SI((0.8 * W[1], 1.2 * W[1]), Z[1])).with_name("SI*SI")

start = time.perf_counter()
minimax = cs.minimax_design(plant, num_impulses=7,
                            max_duration=1.25 * ei.duration)
t_minimax = time.perf_counter() - start
start = time.perf_counter()
tolerance_result = cs.tolerance_design(plant, vtol=0.05)
t_tolerance = time.perf_counter() - start
tolerance = tolerance_result.shaper
print(f"minimax: success {minimax.success} in {t_minimax:.1f} s "
      f"(limited by {minimax.limited_by}); tolerance design: success "
      f"{tolerance_result.success} in {t_tolerance:.1f} s")

ps = np.linspace(0.8, 1.2, 2001)
wn, zeta = cs.mode_samples(plant, ps[:, None])
# Modes by the API's 0-based index (as mode_samples' columns), with their
# nominal frequencies in the header.
print(f"modes by index: mode 0 at {W[0]:g} rad/s, mode 1 at {W[1]:g} rad/s "
      "(nominal); V: the worst over p")
print(f"{'design':<22} {'impulses':>8} {'duration [s]':>12} {'worst F':>9} "
      f"{'V mode 0':>9} {'V mode 1':>9}")
designs = [ei, minimax.shaper.with_name("minimax (7)"), si,
           tolerance.with_name("tolerance design")]
for d in designs:
    worst_f = cs.worst_residual(plant, d)[0]
    v = [d.residual_vibration(wn[:, j], zeta[0, j]).max() for j in range(2)]
    print(f"{d.name:<22} {len(d):>8} {d.duration:>12.4f} {worst_f:>9.5f} "
          f"{v[0]:>9.4f} {v[1]:>9.4f}")

# Simulation check of the tolerance design at its worst parameter: the
# residual amplitude of each mode after the filter ends, relative to the
# unshaped step's initial amplitude (1), is its residual vibration ratio V.
p_worst = tolerance_result.worst_params["p"]
for j in range(2):
    w, z = W[j] * p_worst, Z[j]
    mode = ct.tf([w ** 2], [1, 2 * z * w, w ** 2])
    t = np.linspace(0, tolerance.duration + 6 * np.pi / w, 20001)
    shaped = ct.forced_response(mode, t, tolerance.shape(t)).outputs
    step = ct.forced_response(mode, t, np.ones_like(t)).outputs
    tail = t >= tolerance.duration
    ratio = np.abs(shaped[tail] - 1).max() / np.abs(step - 1).max()
    print(f"mode {j} ({w:.3f} rad/s) at p = {p_worst:.4f}: simulated "
          f"residual ratio {ratio:.4f}, "
          f"V = {tolerance.residual_vibration(w, z):.4f}")

save(cs.residual_response_plot(
    cs.residual_response(designs, plant),
    param_labels={"p": "frequency scale p of both modes [-]"},
    title="Two modes (2 and 7 rad/s): residual energy over the frequency "
          "scale"), out,
     "two_modes_residual.png")
save(cs.profile_plot(cs.profile_response(designs)), out,
     "two_modes_profiles.png")
