"""Gaussian weighting of the uncertain box (docs: Gaussian weighting).

Eq. 17's weight w(p) = exp(-(p - p0)^T Gamma^-1 (p - p0)), as printed (no
1/2: a normal density of covariance Gamma / 2).  Compares the weighted and
the uniform minimax filters.  Writes gaussian_residual.png.
"""

from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

weighted = cs.UncertainPlant(
    lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {"k": (0.7, 1.3)},
    nominal={"k": 1.0}, vectorized=True, distribution=cs.Gaussian(0.05))
print("weights at k = 0.7, 1, 1.3:", weighted.weights([0.7, 1.0, 1.3]))

gauss = cs.minimax_design(weighted)
flat = cs.minimax_design(weighted, weighting="uniform")
for name, r in (("Gaussian", gauss), ("uniform", flat)):
    print(f"{name:8s}: worst weighted F {r.max_cost:.5f}, worst unweighted F "
          f"{cs.worst_residual(weighted, r.shaper)[0]:.5f}")

designs = [flat.shaper.with_name("uniform minimax"),
           gauss.shaper.with_name("Gaussian-weighted minimax")]
save(cs.residual_response_plot(cs.residual_response(designs, weighted),
                               param_labels={"k": "stiffness k [N/m]"}), out,
     "gaussian_residual.png")
