"""Smoothers: a continuous, positive command kernel instead of impulses
(docs: User guide, Smoothers).

Designs the shortest positive smoother with V <= 5 % over a +-20 % band of
a 40 Hz mode (damping 0 to 0.1), compares its residual vibration and its
frequency response with a ZV shaper and an SI shaper of the same band,
checks a step through it on the plant with ct.forced_response, and puts
it on a 1 kHz controller.  Writes smoothers_vibration.png and
smoothers_response.png.
"""

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

f0 = 40.0
w0 = 2 * np.pi * f0                                   # rad/s
band = (0.8 * w0, 1.25 * w0)
result = cs.smoother_design(band, zeta=(0.0, 0.1), vtol=0.05)
smoother = result.smoother.with_name("smoother")
print(result.message)
zv = cs.ZV(w0, 0.05, name="ZV")
si = cs.SI(band, 0.05, vtol=0.05, name="SI")
for s in (zv, smoother, si):
    print(f"{s.name:>9}: length {s.duration * 1e3:6.2f} ms "
          f"({s.duration * f0:.3f} periods)")

# V over frequency and |H(j w)|: the smoother keeps falling above the
# band, the impulse shapers come back to 1.
w = w0 * np.geomspace(0.3, 20, 2000)
fig, (ax_v, ax_h) = plt.subplots(2, 1, sharex=True, figsize=(8, 6),
                                 layout="constrained")
# Line styles as well as colours, so the curves read in grey.
for k, s in enumerate((zv, smoother, si)):
    label = f"{s.name} ({s.duration * 1e3:.1f} ms)"
    ax_v.semilogx(w / w0, 100 * s.residual_vibration(w, 0.05),
                  label=label, **cs.line_style(k))
    ax_h.loglog(w / w0, np.abs(s(1j * w)), label=label, **cs.line_style(k))
ax_v.axhline(5, color="k", lw=0.8, ls=":")
ax_v.axvspan(band[0] / w0, band[1] / w0, color="0.9")
ax_v.set_ylabel("Residual vibration V [%]\n(damping ratio 0.05)")
ax_v.set_ylim(0, 100)
ax_v.set_title("ZV, smoother and SI for a 40 Hz mode (band -20 % to "
               "+25 %, shaded)")
ax_h.set_ylabel(r"Gain $|H(j\omega)|$ [-]")
ax_h.set_title("Frequency response: the smoother keeps falling above the band")
ax_h.set_xlabel(r"Frequency $\omega/\omega_0$ [-] ($\omega_0 = 2\pi \cdot 40$ Hz)")
ax_h.set_ylim(1e-4, 2)
# Beside the axes: the curves fill both panels.
ax_v.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
save(fig, out, "smoothers_vibration.png")

# A step through the smoother into the plant (exact samples of the
# smoothed command on a 1 kHz grid, plant ZOH-discretised).
dt = 1e-3
plant = ct.tf([w0 ** 2], [1, 2 * 0.05 * w0, w0 ** 2])
timepts = np.arange(200) * dt
command = smoother.shape(timepts, 1.0)
stream = cs.StreamingShaper(smoother, dt)
assert np.array_equal(stream.process(np.ones(200)), command)
discrete = ct.sample_system(plant, dt, "zoh")
shaped = ct.forced_response(discrete, timepts, command)
unshaped = ct.forced_response(discrete, timepts, np.ones(200))
fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
ax.plot(timepts, unshaped.outputs, color="0.6", label="unshaped step",
        **cs.line_style(0))
ax.plot(timepts, shaped.outputs, label="through the smoother",
        **cs.line_style(1))
ax.plot(timepts, command, color="k", label="smoothed command",
        **cs.line_style(2))
ax.set_xlabel("Time [s]")
ax.set_ylabel("Output y [-] (unit step)")
ax.set_title("A step into the 40 Hz mode, unshaped and smoothed")
ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
save(fig, out, "smoothers_response.png")
late = timepts > smoother.duration + dt
print(f"residual swing after the smoother: "
      f"{np.ptp(shaped.outputs[late]):.4f} (unshaped "
      f"{np.ptp(unshaped.outputs[late]):.4f})")
print(smoother.to_c(dt, name="smoother")[:60], "...")
