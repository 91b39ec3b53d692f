"""A first shaper on a python-control plant (docs: Getting started).

Designs a ZVD shaper for the mode of a lightly damped plant, simulates the
shaped step with ct.forced_response and compares it with the unshaped step
and a ZV shaper.  Writes first_shaper.png and first_shaper_comparison.png.
"""

import control as ct
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

plant = ct.tf([1.0], [1.0, 0.2, 1.0], name="plant")   # wn = 1 rad/s, zeta = 0.1
zvd = cs.ZVD.from_plant(plant)                         # robust to frequency errors
# Twice the shaper's duration on a grid holding every impulse time: the
# move and the rest after it.
response = cs.shaped_response(plant, zvd, zvd.duration / 100 * np.arange(201))
print(zvd)                                             # a ct.TimeResponseData
cplt = cs.shaped_response_plot(response)
cplt.axes[0, 0].set_ylabel("Output y (normalised)")
cplt.axes[1, 0].set_ylabel("Command u (normalised)")
save(cplt, out, "first_shaper.png")

# The unshaped step and a ZV shaper on the same grid (every impulse on it).
zv = cs.ZV.from_plant(plant)
unshaped = cs.Shaper([1.0], [0.0], name="unshaped")
timepts = zv.duration / 100 * np.arange(1000)
responses = [cs.shaped_response(plant, s, timepts) for s in (unshaped, zv, zvd)]
cplt = cs.shaped_response_plot(
    responses, title="Step of the plant: unshaped, ZV and ZVD")
cplt.axes[0, 0].set_ylabel("Output y (normalised)")
cplt.axes[1, 0].set_ylabel("Command u (normalised)")
save(cplt, out, "first_shaper_comparison.png")
