"""Fixtures shared by the design tests: the paper's Example A plant and
the two-mode plant of ``example_plants.two_modes`` with ``p`` in
[0.8, 1.2] (one of each per test module)."""

import pytest
from example_plants import two_modes

import control_shapers as cs
from control_shapers import paper


@pytest.fixture(scope="module")
def example_a():
    return paper.spring_mass_dashpot()


@pytest.fixture(scope="module")
def two_mode_plant():
    return cs.UncertainPlant(two_modes, {"p": (0.8, 1.2)}, nominal={"p": 1.0})
