"""Monte Carlo robustness analysis (docs: Robustness analysis).

Distribution of the residual energy of ZVD, EI and the minimax filter over
4096 Sobol samples of the stiffness, uniform and Gaussian.  Writes
monte_carlo_ecdf.png and monte_carlo_hist.png.
"""

from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

plant = cs.UncertainPlant(
    lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {"k": (0.7, 1.3)},
    nominal={"k": 1.0}, vectorized=True, distribution=cs.Gaussian(0.05))
minimax = cs.minimax_design(plant, weighting="uniform").shaper
shapers = [cs.ZVD(1.0, 0.1), cs.EI(1.0, 0.1), minimax]

uniform = cs.monte_carlo(plant, shapers, num=4096, seed=0)
print("uniform over the box:")
print(uniform)
gaussian = cs.monte_carlo(plant, shapers, num=4096, method="gaussian", seed=0)
print("Gaussian:")
print(gaussian)

save(uniform.plot(), out, "monte_carlo_ecdf.png")
save(cs.monte_carlo_plot(gaussian, kind="hist"), out, "monte_carlo_hist.png")
