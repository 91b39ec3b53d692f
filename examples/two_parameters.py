"""Several uncertain parameters (docs: Several uncertain parameters).

The spring-mass-dashpot with mass m in [0.8, 1.2] and stiffness k in
[0.7, 1.3]: minimax design on an 11 x 11 grid with the worst-case check
over the whole box, and the residual maps of ZVD and the minimax filter.
Writes two_parameters_map.png.
"""

import matplotlib.pyplot as plt
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

plant = cs.UncertainPlant(
    lambda m, k: cs.MechanicalSystem(m, 0.2, k, k),
    {"m": (0.8, 1.2), "k": (0.7, 1.3)}, nominal={"m": 1.0, "k": 1.0},
    vectorized=True)
result = cs.minimax_design(plant, grid=11)
print(result.shaper)
print(f"worst F: minimax {result.max_cost:.4f} at {result.worst_params}, "
      f"ZVD {cs.worst_residual(plant, result.initial)[0]:.4f}")

fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
# The starting guess is ZV x ZV of the nominal mode, that is ZVD.
data = cs.residual_response([result.initial.with_name("ZVD"), result.shaper],
                            plant)
cplt = cs.residual_response_plot(
    data, ax=axes, param_labels={"m": "mass m [kg]", "k": "stiffness k [N/m]"})
fig.suptitle("Residual energy of ZVD and the minimax filter over mass and "
             "stiffness")
save(cplt, out, "two_parameters_map.png")
