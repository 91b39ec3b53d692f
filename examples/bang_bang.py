"""Bang-bang design for a plant with a rigid-body mode (docs: Bang-bang).

The paper's Example B, the floating oscillator (two unit masses, spring k
in [0.7, 1.3], |u| <= 1, rest-to-rest move from 0 to 1): the time-optimal
profile (Eq. 50), the three- and five-switch minimax profiles (Eqs. 51 and
53) and the general five-switch profile with zero residual at k = 1
(Eq. 52), simulated exactly.  Writes bangbang_profiles.png,
bangbang_residual.png and bangbang_response.png.
"""

import matplotlib.pyplot as plt
import numpy as np
from _common import output_dir, save

import control_shapers as cs

out = output_dir(__doc__)


def oscillator(k):
    K = np.array([[k, -k], [-k, k]])
    return cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), K, [1.0, 0.0],
                               target=[1.0, 1.0], virtual_spring=[1.0, 0.0])


plant = cs.UncertainPlant(oscillator, {"k": (0.7, 1.3)}, nominal={"k": 1.0})
designs = {
    "time-optimal": cs.bangbang_design(plant, 3, objective="time", grid=11),
    "3-switch minimax": cs.bangbang_design(plant, 3, grid=11),
    "5-switch minimax": cs.bangbang_design(plant, 5, grid=11),
    "5-switch general, F(1) = 0": cs.bangbang_design(
        plant, 5, zero_at_nominal=True, antisymmetric=False, grid=11),
}
profiles = []
for name, result in designs.items():
    times = np.append(result.profile.switch_times, result.profile.t_final)
    print(f"{name:28s} times {np.round(times, 4)}  worst F "
          f"{result.max_cost:.4f}")
    profiles.append(result.profile.with_name(name))

# One axes per profile (small multiples): four staircases on one axes
# hide each other.
fig, axs = plt.subplots(len(profiles), 1, sharex=True, figsize=(6.4, 6.4),
                        layout="constrained")
for axes, profile in zip(axs, profiles):
    cs.profile_plot(cs.profile_response(profile), ax=axes)
    axes.set_title(profile.name, fontsize="medium")
    axes.set_ylabel("Force u [N]")
    if axes is not axs[-1]:
        axes.set_xlabel("")
fig.suptitle("Bang-bang profiles of the floating oscillator (|u| \u2264 1 N)")
save(fig, out, "bangbang_profiles.png")
save(cs.residual_response_plot(
    cs.residual_response(profiles, plant), param_labels={"k": "k [N/m]"},
    title="Residual energy of the bang-bang profiles over k"), out,
    "bangbang_residual.png")

system = oscillator(1.0).to_ss(name="floating oscillator")
system.update_names(inputs=["force u"], outputs=["mass 1", "mass 2"])
response = cs.bangbang_response(system, profiles[0], tail=5.0)
print("final state at k = 1:", np.round(response.states[:, -1], 9))
title = "Time-optimal move of the floating oscillator at k = 1 N/m"
cplt = cs.shaped_response_plot(response, output=0, label="mass 1 (pushed)",
                               title=title)
# Onto the output axes only: the force is one input, drawn once.
cs.shaped_response_plot(response, output=1, label="mass 2",
                        ax=cplt.axes[0, 0], title=False)
cplt.axes[0, 0].set_ylabel("Position [m]")
cplt.axes[1, 0].set_ylabel("Force u [N]")
save(cplt, out, "bangbang_response.png")
