"""Digital implementation (docs: Digital implementation).

Digitises a ZVD shaper at 10 Hz three ways (nearest, linear, split),
tabulates the residual vibration each leaves, builds the FIR filter with
to_tf and simulates a discrete-time plant.  Writes digital_responses.png.
"""

import control as ct
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

plant = ct.tf([1.0], [1.0, 0.2, 1.0], name="plant")
zvd = cs.ZVD.from_plant(plant)
dt = 0.1
for method, V in cs.digitize_residuals(zvd, dt).items():
    print(f"{method:10s} residual vibration {V:.2e}")

digital = zvd.digitize(dt)                 # method='split'
H = digital.to_tf(dt)                      # FIR filter for the controller
print(digital)
discrete = ct.sample_system(plant, dt, "zoh", name="plant")
shaped = cs.shaped_response(discrete, digital)
series = ct.step_response(ct.series(H, discrete), shaped.time)
assert np.allclose(series.outputs, shaped.outputs, atol=1e-12)

names = {"nearest": "ZVD rounded to the nearest sample",
         "split": "ZVD split over neighbouring samples"}
responses = [cs.shaped_response(discrete, zvd.digitize(dt, method=m,
                                                       name=names[m]))
             for m in ("nearest", "split")]
cplt = cs.shaped_response_plot(
    responses, title=f"ZVD digitised at dt = {dt} s: the step of the "
    "sampled plant, its end magnified")
cplt.axes[0, 0].set_ylim(0.95, 1.05)
cplt.axes[0, 0].set_xlim(0.0, 3 * zvd.duration)
cplt.axes[0, 0].set_ylabel("Output y (normalised)")
cplt.axes[1, 0].set_ylabel("Command u (normalised)")
save(cplt, out, "digital_responses.png")
