"""Minimax design of a robust time-delay filter (docs: Minimax design).

The paper's Example A: m y'' + c y' + k y = k r with the stiffness k
uncertain in [0.7, 1.3].  Designs the minimax filter (Eq. 41) and the one
with zero residual at the nominal stiffness (Eq. 43), prints the result
fields and plots the residual energy against k.  Also designs for the same
plant written as a python-control transfer function.  Writes
minimax_residual.png and minimax_profiles.png.
"""

import control as ct
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)

plant = cs.UncertainPlant(
    lambda k: cs.MechanicalSystem(1.0, 0.2, k, k),   # m y'' + c y' + k y = k r
    {"k": (0.7, 1.3)}, nominal={"k": 1.0}, vectorized=True)

result = cs.minimax_design(plant)                     # 3 impulses from ZVD
exact = cs.minimax_design(plant, zero_at_nominal=True)  # 4 impulses, F(1) = 0
for r in (result, exact):
    print(r.shaper)
    print(f"  worst F {r.max_cost:.5f} at {r.worst_params}, F at nominal "
          f"{r.nominal_cost:.2e}, success {r.success}, {r.nit} iterations, "
          f"{r.refinements} refinement(s), grid of {len(r.grid)} points")

# Your own python-control plant: the residual is then the ringing of its
# lightly damped modes (modal weight; see examples/closed_loop.py).
mine = cs.UncertainPlant(lambda k: ct.tf([k], [1.0, 0.2, k]),
                         {"k": (0.7, 1.3)}, nominal={"k": 1.0})
print("transfer-function plant:", cs.minimax_design(mine).shaper)

# The starting guess is ZV x ZV of the nominal mode, that is ZVD.
designs = [result.initial.with_name("ZVD"), result.shaper, exact.shaper]
save(cs.residual_response_plot(cs.residual_response(designs, plant),
                               param_labels={"k": "stiffness k [N/m]"}),
     out, "minimax_residual.png")
save(cs.profile_plot(cs.profile_response(designs)), out, "minimax_profiles.png")
