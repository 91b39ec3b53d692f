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
response = cs.shaped_response(plant, zvd)              # ct.TimeResponseData
print(zvd)
save(response.plot(), out, "first_shaper.png")

# The unshaped step and a ZV shaper on the same grid (every impulse on it).
zv = cs.ZV.from_plant(plant)
unshaped = cs.Shaper([1.0], [0.0], name="unshaped")
timepts = zv.duration / 100 * np.arange(1000)
responses = [cs.shaped_response(plant, s, timepts) for s in (unshaped, zv, zvd)]
save(cs.shaped_response_plot(responses), out, "first_shaper_comparison.png")
