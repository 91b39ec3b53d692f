"""``python -m control_shapers``: the paper reproduction end to end."""

import subprocess
import sys

import pytest

from control_shapers import __main__ as main_module
from control_shapers import paper

FIGURES = {"classic_residual_vibration.png",
           "fig3_residual_energy_eq40_eq41.png",
           "fig4_residual_energy_eq43.png",
           "fig5_profiles_three_switch.png",
           "fig6_residual_energy_three_switch.png",
           "fig7_residual_energy_five_switch.png",
           "fig8_profiles_five_switch.png"}


def test_quick_run_passes_and_writes_figures(tmp_path, capsys):
    assert main_module.main(["--quick", "--out", str(tmp_path)]) == 0
    assert {p.name for p in tmp_path.iterdir()} == FIGURES
    out = capsys.readouterr().out
    for eq in ("Eq. 39", "Eq. 41", "Eq. 43", "Eq. 50", "Eq. 53", "Table 1"):
        assert eq in out
    assert "FAIL" not in out
    assert "checks passed" in out


def test_a_deviation_fails_the_run(tmp_path, monkeypatch, capsys):
    wrong = dict(paper.PRINTED, eq39=([0.6, 0.4], [0.0, 3.1574]))
    monkeypatch.setattr(paper, "PRINTED", wrong)
    assert main_module.main(["--quick", "--no-figures"]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "FAILED: Eq. 39 amplitudes" in out


@pytest.mark.slow
def test_table1_simulation_side(capsys):
    checks = main_module.table1_section(quick=False, grid=2)
    assert [c.ok for c in checks] == [True]
    assert "ratio:" in capsys.readouterr().out


@pytest.mark.slow
def test_help_documents_every_option():
    result = subprocess.run([sys.executable, "-m", "control_shapers",
                             "--help"], capture_output=True, text=True,
                            check=True)
    for option in ("--out", "--quick", "--no-figures", "--grid",
                   "--table1-grid"):
        assert option in result.stdout


def test_bad_option_values():
    with pytest.raises(SystemExit):
        main_module.main(["--grid", "2"])
