"""From an accelerometer CSV to a shaper and its C header (docs: From a
measurement to a shaper, "An accelerometer file").

A printer's resonance test as its tooling writes it: the toolhead follows a
commanded 10-120 Hz chirp (the command is known) while an accelerometer
samples at 3200 Hz and the file holds ``#time,accel_x,accel_y,accel_z``.
The axis is simulated here (modes at 41.3 Hz, zeta 0.071, and 63.8 Hz,
zeta 0.105; 2 % sensor noise), written to a CSV file and read back with
``read_measurement_csv``.  The modes are estimated from the commanded
position and the measured acceleration, an SI shaper is designed over
their intervals and checked on the true modes, and its C header is
written for the firmware (``shaper_x.h``).  Writes
from_accelerometer_csv.png (the measured and fitted acceleration, the
whole record and a zoom of 0.1 s at the first mode).
"""

import os

import control as ct
import matplotlib.pyplot as plt
import numpy as np
import scipy.signal
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

# -- the test, as the tooling records it ------------------------------------
FS = 3200.0                                     # accelerometer rate, Hz
TRUE_WN = 2 * np.pi * np.array([41.3, 63.8])    # rad/s
TRUE_ZETA = np.array([0.071, 0.105])
s = ct.tf("s")
position = sum(ct.tf([w ** 2], [1.0, 2 * z * w, w ** 2])
               for w, z in zip(TRUE_WN, TRUE_ZETA))
axis = ct.ss(s * s * position)                  # acceleration per metre

t = np.arange(19200) / FS                       # 6 s
command = 1e-3 * scipy.signal.chirp(t, 10.0, t[-1], 120.0)   # metres
accel = ct.forced_response(axis, t, command).outputs
rng = np.random.default_rng(0)
accel = accel + 0.02 * np.std(accel) * rng.standard_normal(t.size)

path = os.path.join(out, "resonances_x.csv")
with open(path, "w") as f:
    f.write("#time,accel_x,accel_y,accel_z\n")
    for row in zip(8000.0 + t, accel, 0.01 * rng.standard_normal(t.size),
                   9.81 + 0.01 * rng.standard_normal(t.size)):
        f.write("%.6f,%.3f,%.3f,%.3f\n" % row)

# -- read it back, estimate the modes ---------------------------------------
record = cs.read_measurement_csv(path)
print(f"read {len(record['time'])} samples of {list(record)}")
# The stamps are the tooling's (8000 s since start, 6 decimals): they are
# checked against their own rounding and replaced by a uniform grid.
modes = cs.estimate_modes((record["time"], record["accel_x"], command))
print(modes)
for m, w, z in zip(modes, TRUE_WN, TRUE_ZETA):
    print(f"  {m.wn / (2 * np.pi):.2f} Hz (true {w / (2 * np.pi):.2f}), "
          f"zeta {m.zeta:.4f} (true {z})")

# -- a shaper over the intervals (damping intervals included) ---------------
result = cs.si_from_modes(modes, vtol=0.05, widen=3.0)
shaper = result.shaper
print(result.message)
for w, z in zip(TRUE_WN, TRUE_ZETA):
    v = shaper.residual_vibration(w, z)
    print(f"true mode {w / (2 * np.pi):.1f} Hz: V = {v:.4f}")
    assert v <= 0.05

# -- the C header for the firmware ------------------------------------------
dt = 1.0 / FS
digital = shaper.digitize(dt)
header = digital.to_c(dt, name="shaper_x")
with open(os.path.join(out, "shaper_x.h"), "w") as f:
    f.write(header)
print(f"shaper: {len(digital)} taps over {digital.duration * 1e3:.2f} ms; "
      f"wrote {os.path.join(out, 'shaper_x.h')}")

# -- the fit ----------------------------------------------------------------
fitted = ct.forced_response(modes.model, t, command).outputs + modes.offset
# At full length 6 s of a 3200 Hz record is a solid band: a second panel
# zooms into 0.1 s around the time the chirp crosses the first mode.
f_mode = modes.wn[0] / (2 * np.pi)
t_mode = (f_mode - 10.0) / (120.0 - 10.0) * t[-1]
zoom = (t_mode - 0.05, t_mode + 0.05)
inside = (t >= zoom[0]) & (t <= zoom[1])
fig = plt.figure(figsize=(9, 7.5), layout="constrained")
ax, ax_zoom, ax_res = fig.subplots(3, 1, height_ratios=[1.0, 1.0, 0.8])
ax_res.sharex(ax)
ax.plot(t, record["accel_x"], lw=0.5, color="0.6", label="accel_x (measured)")
ax.plot(t, fitted, "k-", lw=0.4, label="fitted modes")
ax.axvspan(*zoom, color="tab:orange", alpha=0.3, lw=0,
           label="zoomed below")
ax.set_ylabel("Acceleration [m/s$^2$]")
ax.set_title("Chirp test of the x axis: measured acceleration and the fitted "
             "modes")
# Beside the axes: the record fills the panel.
ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
ax_zoom.plot(t[inside], record["accel_x"][inside], ".", ms=3, color="0.5",
             label="accel_x (measured)")
ax_zoom.plot(t[inside], fitted[inside], "k-", lw=1.0, label="fitted modes")
ax_zoom.set_ylabel("Acceleration [m/s$^2$]")
ax_zoom.set_xlabel("Time [s]")
ax_zoom.set_title(f"Zoom: 0.1 s around {t_mode:.2f} s, where the chirp "
                  f"crosses the mode at {f_mode:.1f} Hz")
ax_zoom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
ax_res.plot(t, record["accel_x"] - fitted, lw=0.5, color="0.3")
ax_res.set_ylabel("Residual [m/s$^2$]")
ax_res.set_xlabel("Time [s]")
ax_res.set_title("Measured minus fitted (the sensor noise)")
save(fig, out, "from_accelerometer_csv.png")
