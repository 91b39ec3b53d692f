"""Choosing a shaper from estimated modes (docs: Choosing a shaper).

A two-mode machine was measured: its modes are known only to +-20 % in
frequency (wn 2 and 7 rad/s, zeta 0.02 and 0.05), as a modal fit reports
them with confidence intervals.  compare_shapers evaluates the classic
shapers, the specified-insensitivity shaper over both bands and a minimax
design on the worst residual vibration over the intervals, recommends one,
and draws the calibration chart over a measured frequency response
(simulated here with 1 % complex noise).  The recommended shaper is then
checked on the "true" machine with ct.forced_response.
Writes compare_shapers.png.
"""

import control as ct
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

# The true machine (unknown to the designer): modes inside the intervals.
true_modes = [(2.2, 0.02), (6.3, 0.05)]
machine = sum((ct.tf([0.5 * w ** 2], [1, 2 * z * w, w ** 2])
               for w, z in true_modes), ct.tf([0], [1]))

# What a modal fit of a measurement reports (intervals on wn, rad/s).
modes = [{"wn": 2.0, "zeta": 0.02, "wn_interval": (1.6, 2.4)},
         {"wn": 7.0, "zeta": 0.05, "wn_interval": (5.6, 8.4)}]

result = cs.compare_shapers(modes, vtol=0.05)
print(result)

si = cs.si_from_modes(modes, vtol=0.05)
print(f"\nSI over both bands: {si.method} design {si.shaper.duration:.3f} s, "
      f"cascade of the per-mode SI shapers {si.cascade.duration:.3f} s")

# A measured frequency response with 1 % complex noise, for the chart.
rng = np.random.default_rng(0)
omega = np.geomspace(0.6, 15, 400)
response = machine(1j * omega)
noise = 0.01 * np.abs(response) * (rng.standard_normal(omega.size)
                                   + 1j * rng.standard_normal(omega.size))
measured = ct.frd(response + noise, omega, name="measured")
save(result.plot(data=measured, title="Two-mode machine, modes estimated at "
                 "2 and 7 rad/s (\u00b120 %): the candidates' residual "
                 "vibration"), out, "compare_shapers.png")

# Verification on the true machine, one simulated mode at a time (exact
# ZOH simulation: the shaper is put on a 1 ms grid first, keeping the sum
# and the first moment of its amplitudes).
best = result.recommended.shaper
dt = 1e-3
digital = best.digitize(dt, method="linear")
timepts = dt * np.arange(round((best.duration + 10.0) / dt))
for w, z in true_modes:
    mode = ct.tf([w ** 2], [1, 2 * z * w, w ** 2], name="mode")
    sim = cs.shaped_response(mode, digital, timepts)
    v = cs.measured_residual_vibration(sim, w, z)
    print(f"{result.recommended.name} on the true mode {w:g} rad/s: "
          f"V = {100 * v:.2f} % (closed form "
          f"{100 * best.residual_vibration(w, z):.2f} %)")
