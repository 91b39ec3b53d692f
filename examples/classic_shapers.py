"""The classic shaper families and their conventions (docs: Shapers).

Prints the shapers of a 1 rad/s mode with damping 0.1 and their 5 %
insensitivity bands, plots their residual vibration against frequency,
their impulses, and the Bode plot of the plant with a ZVD shaper (exact
frequency response, Shaper.to_frd).  Writes classic_residual_vibration.png,
classic_impulses.png and classic_bode.png.
"""

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

wn, zeta, vtol = 1.0, 0.1, 0.05          # undamped natural frequency in rad/s
shapers = [cs.ZV(wn, zeta), cs.ZVD(wn, zeta), cs.MZV(wn, zeta),
           cs.EI(wn, zeta, vtol=vtol), cs.TwoHumpEI(wn, zeta, vtol=vtol),
           cs.UMZV(wn, zeta)]
# Plain-ASCII words, not symbols: the output may go to a console or a log
# file of any encoding.
print(f"Shapers of one mode: undamped natural frequency {wn:g} rad/s, "
      f"damping ratio {zeta:g}")
for s in shapers:
    low, high = s.insensitivity(wn, zeta, vtol=vtol)
    print(f"{s.name:10s} duration {s.duration:7.4f} s, sum A = "
          f"{s.amplitudes.sum():.3f}, 5 % band [{low:.3f}, {high:.3f}] rad/s")

# Conventions: arguments in rad/s (hertz only through from_hz), cascades,
# conversions.
assert cs.ZV.from_hz(0.5) == cs.ZV(np.pi)
assert cs.ZV(wn, zeta) ** 2 == cs.ZVD(wn, zeta)
dt = np.pi / 4                           # a quarter of ZV(1 rad/s)'s duration
print(f"FIR filter of ZV(1 rad/s), undamped, at dt = {dt:.4f} s:",
      cs.ZV(1.0).to_tf(dt))

band = cs.residual_vibration_response(shapers, wn, zeta,
                                      omega_limits=(0.4, 1.6))
save(cs.residual_vibration_plot(band, vtol=vtol), out, "classic_residual_vibration.png")
# One row per shaper on a shared time axis (small multiples): stems at
# equal times on one axes hide each other.
fig, axs = plt.subplots(4, 1, sharex=True, figsize=(6.4, 6.4),
                        layout="constrained")
for axes, shaper in zip(axs, shapers[:4]):
    cs.impulse_plot(shaper, ax=axes)
    axes.set_title(shaper.name, fontsize="medium")
    if axes is not axs[-1]:
        axes.set_xlabel("")
fig.suptitle(rf"Impulse sequences of the classic shapers ($\omega_n$ = {wn:g} "
             rf"rad/s, $\zeta$ = {zeta:g})")
save(fig, out, "classic_impulses.png")

plant = ct.tf([wn**2], [1.0, 2 * zeta * wn, wn**2], name="plant")
omega = np.logspace(-1, 1, 400)
shaped = ct.frd(cs.ZVD(wn, zeta).to_frd(omega) * ct.frd(plant, omega),
                name="ZVD * plant")
# Name the FRD explicitly: python-control 0.10.1 leaves it unnamed.
# One call for both systems (a second call into the same figure hides its
# title); python-control varies only the colour, so the package's line
# styles are added to the lines and the legend.  The legend on the phase
# axes, lower left, off the magnitude plot's notches.
cplt = ct.bode_plot([ct.frd(plant, omega, name="plant"), shaped],
                    legend_map=np.array([[None], ["lower left"]]),
                    title="Bode plot of the plant, unshaped and with ZVD")
for lines in cplt.lines.flat:
    for k, line in enumerate(lines):
        line.set(**cs.line_style(k))
for k, handle in enumerate(cplt.legend[1, 0].legend_handles):
    handle.set(**cs.line_style(k))
save(cplt, out, "classic_bode.png")
