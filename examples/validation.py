"""Validation with ct.forced_response (docs: Validation).

Simulates shaped steps exactly (ZOH on a grid holding every impulse time)
and with continuous forced_response (linear interpolation: an O(dt) error),
measures the residual vibration from the simulations and compares it with
the closed form.  Writes validation_responses.png.
"""

import control as ct
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

plant = ct.tf([1.0], [1.0, 0.2, 1.0], name="plant")        # 1 rad/s, zeta 0.1
stiffer = ct.tf([1.44], [1.0, 0.24, 1.44], name="stiffer")  # 1.2 rad/s
zv, zvd = cs.ZV.from_plant(plant), cs.ZVD.from_plant(plant)

exact = cs.shaped_response(plant, zv)                        # method='zoh'
ramps = cs.shaped_response(plant, zv, method="continuous")
print("measured V, ZOH (exact):       ",
      cs.measured_residual_vibration(exact, 1.0, 0.1))
print("measured V, continuous (ramps):",
      cs.measured_residual_vibration(ramps, 1.0, 0.1))

for shaper in (zv, zvd):
    response = cs.shaped_response(stiffer, shaper)
    measured = cs.measured_residual_vibration(response, 1.2, 0.1)
    closed = shaper.residual_vibration(1.2, 0.1)
    print(f"{shaper.name} on the stiffer plant: measured {measured:.6f}, "
          f"closed form {closed:.6f}")
    assert abs(measured - closed) < 1e-9

cplt = cs.shaped_response_plot(
    [cs.shaped_response(stiffer, zv), cs.shaped_response(stiffer, zvd)],
    title=r"ZV and ZVD on the stiffer plant ($\omega_n$ = 1.2 rad/s, designed for 1)")
cplt.axes[0, 0].set_ylabel("Output y (normalised)")
cplt.axes[1, 0].set_ylabel("Command u (normalised)")
save(cplt, out, "validation_responses.png")
