"""From a measurement to a shaper (docs: From a measurement to a shaper).

Simulates a step test on a two-mode plant (wn = 2 and 7 rad/s, zeta = 0.02
and 0.05) with 1 % sensor noise and a 0.2 % LSB, estimates the modes with
confidence intervals, designs one SI shaper per mode over its intervals,
checks the cascade on the true plant, and repeats the estimate from a
measured frequency response with 1 % complex noise.  Writes
from_measurement_fit.png (record and fitted model) and
from_measurement_responses.png (unshaped and shaped steps on the true
plant).
"""

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

TRUE_WN, TRUE_ZETA = [2.0, 7.0], [0.02, 0.05]
plant = ct.tf([4.0], [1.0, 0.08, 4.0]) + ct.tf([24.5], [1.0, 0.7, 49.0])
plant = ct.ss(plant, name="true plant")
rng = np.random.default_rng(1)

# -- the test: a unit step, 20 s at 40 Hz, noisy quantised sensor ---------
t = np.arange(0.0, 20.0, 0.025)
clean = ct.step_response(plant, t).outputs
y = clean + 0.01 * np.std(clean) * rng.standard_normal(t.size)
lsb = 0.002 * np.ptp(y)
y = lsb * np.round(y / lsb)
test = ct.TimeResponseData(t, y, inputs=np.ones_like(t), issiso=True,
                           sysname="step test")

modes = cs.estimate_modes(test)
print(modes)

# -- design over the intervals, check on the true plant ------------------
vtol = 0.05
shaper = None
for m in modes:
    si = cs.SI(m.wn_interval, m.zeta_interval, vtol=vtol)
    shaper = si if shaper is None else shaper * si
for w, z in zip(TRUE_WN, TRUE_ZETA):
    V = shaper.residual_vibration(w, z)
    print(f"true mode wn = {w} rad/s, zeta = {z}: V = {V:.4f} (vtol {vtol})")
    assert V <= vtol
print(f"shaper duration {shaper.duration:.3f} s")

# -- the same from a measured frequency response -------------------------
omega = np.linspace(0.5, 12.0, 300)
h = plant(1j * omega)                 # the complex frequency response
noise = (rng.standard_normal(omega.size)
         + 1j * rng.standard_normal(omega.size)) / np.sqrt(2)
fmodes = cs.estimate_modes(ct.frd(h * (1 + 0.01 * noise), omega,
                                  name="measured"))
print(fmodes)
for m, w in zip(fmodes, TRUE_WN):
    assert abs(m.wn / w - 1) < 0.01

# -- figures ---------------------------------------------------------------
fitted = ct.step_response(modes.model, t).outputs
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
top.plot(t, y, ".", ms=2, label="measured (noise, LSB)")
top.plot(t, fitted, label="fitted modal model")
top.set_ylabel("Output y [-]")
top.legend(loc="lower right")
bottom.plot(t, y - fitted, lw=0.8)
bottom.set_ylabel("Fit residual [-]")
bottom.set_xlabel("Time [s]")
fig.suptitle("Step test and the fitted modes\n" + "; ".join(
    rf"mode {i}: $\omega_n$ = {m.wn:.3f} rad/s, $\zeta$ = {m.zeta:.4f}"
    for i, m in enumerate(modes)),
    fontsize=10)
save(fig, out, "from_measurement_fit.png")

# A controller runs the shaper on its sample grid (here 1 kHz): digitise it
# keeping its value at the estimated modes, then simulate exactly (ZOH).
dt = 0.001
digital = shaper.digitize(dt, wn=modes.wn, zeta=modes.zeta)
for w, z in zip(TRUE_WN, TRUE_ZETA):
    assert digital.residual_vibration(w, z) <= vtol
timepts = np.arange(0.0, 15.0 + dt / 2, dt)
unshaped = cs.shaped_response(plant, cs.Shaper([1.0], [0.0], name="unshaped"),
                              timepts)
shaped = cs.shaped_response(plant, digital, timepts)
cplt = cs.shaped_response_plot(
    [unshaped, shaped], title="Step of the true plant: unshaped and with the "
    "SI cascade (digitised at 1 kHz)")
cplt.axes[0, 0].set_ylabel("Output y [-]")
cplt.axes[1, 0].set_ylabel("Command u (normalised)")
save(cplt, out, "from_measurement_responses.png")
