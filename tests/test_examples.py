"""The scripts in examples/ run unattended and write their figures.

Each script runs in a subprocess with the Agg backend, in a temporary
working directory, with its figures sent there by ``--out``; the test
checks the exit status and that every PNG the script announces exists and
is not empty.  Every figure is checked as it is saved (a hook on
``Figure.savefig`` in the subprocess runs
:func:`figure_checks.figure_problems`): a title, labelled axes with units,
no legend over data, lines distinguishable in grey.
"""

import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples"
SCRIPTS = sorted(p for p in EXAMPLES.glob("*.py") if not p.name.startswith("_"))

# Figures each example must write (a rename shows up here).
EXPECTED = {
    "bang_bang.py": ["bangbang_profiles.png", "bangbang_residual.png",
                     "bangbang_response.png"],
    "compare_shapers.py": ["compare_shapers.png"],
    "closed_loop.py": ["closed_loop_response.png",
                       "closed_loop_residual.png"],
    "classic_shapers.py": ["classic_residual_vibration.png",
                           "classic_impulses.png", "classic_bode.png"],
    "deploy_shaper.py": [],
    "design_sweep.py": ["design_sweep.png"],
    "digital.py": ["digital_responses.png"],
    "from_accelerometer_csv.py": ["from_accelerometer_csv.png"],
    "from_measurement.py": ["from_measurement_fit.png",
                            "from_measurement_responses.png"],
    "first_shaper.py": ["first_shaper.png", "first_shaper_comparison.png"],
    "gaussian_weighting.py": ["gaussian_residual.png"],
    "minimax_design.py": ["minimax_residual.png", "minimax_profiles.png"],
    "monte_carlo.py": ["monte_carlo_ecdf.png", "monte_carlo_hist.png"],
    "scheduled_crane.py": ["scheduled_crane.png"],
    "two_modes.py": ["two_modes_residual.png", "two_modes_profiles.png"],
    "smoothers.py": ["smoothers_vibration.png", "smoothers_response.png"],
    "two_parameters.py": ["two_parameters_map.png"],
    "validation.py": ["validation_responses.png"],
}


# Runs a script with every figure checked before it is saved; the
# problems are printed as one JSON line at the end.
_CHECKED_RUN = """
import json, os, runpy, sys
sys.path[:0] = [{tests!r}, os.path.dirname({script!r})]
from matplotlib.figure import Figure
from figure_checks import figure_problems
problems, save = {{}}, Figure.savefig
def checked(fig, fname, *args, **kwargs):
    problems[os.path.basename(str(fname))] = figure_problems(fig)
    return save(fig, fname, *args, **kwargs)
Figure.savefig = checked
sys.argv = [{script!r}, *sys.argv[1:]]
try:
    runpy.run_path({script!r}, run_name="__main__")
finally:
    print("figure problems: " + json.dumps(problems))
"""


def test_every_example_is_listed():
    assert sorted(EXPECTED) == [p.name for p in SCRIPTS]


@pytest.mark.slow
@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_example_runs(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("CONTROL_SHAPERS_EXAMPLES_OUT", None)
    figures = tmp_path / "figures"
    code = _CHECKED_RUN.format(tests=str(pathlib.Path(__file__).parent),
                               script=str(script))
    proc = subprocess.run(
        [sys.executable, "-c", code, "--out", str(figures)], cwd=tmp_path,
        env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    report = re.search(r"^figure problems: (.*)$", proc.stdout, re.MULTILINE)
    problems = json.loads(report.group(1))
    assert sorted(problems) == sorted(EXPECTED[script.name])
    assert not any(problems.values()), problems
    written = re.findall(r"^wrote (.+\.png)$", proc.stdout, re.MULTILINE)
    assert sorted(pathlib.Path(w).name for w in written) == \
        sorted(EXPECTED[script.name])
    for name in EXPECTED[script.name]:
        path = figures / name
        assert path.is_file() and path.stat().st_size > 1000, name
    # Nothing is written outside the output folder.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures"]


@pytest.mark.slow
def test_default_output_is_cwd(tmp_path):
    """Without --out (and without the variable) figures go to the cwd."""
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("CONTROL_SHAPERS_EXAMPLES_OUT", None)
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / "validation.py")], cwd=tmp_path,
        env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "validation_responses.png").is_file()
