"""``python -m control_shapers``: the paper reproduction end to end."""

import inspect
import subprocess
import sys

import pytest

import control_shapers as cs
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


def test_unwritable_out_is_a_clean_error(tmp_path, capsys):
    # A file where the folder should be (root ignores permission bits).
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    for out in (blocker, blocker / "sub"):
        assert main_module.main(["--quick", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert "error: cannot write the figures to --out" in err
        assert str(out) in err and "Traceback" not in err


@pytest.mark.slow
def test_unwritable_out_exit_status_from_the_shell(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    result = subprocess.run([sys.executable, "-m", "control_shapers",
                             "--quick", "--out", str(blocker / "sub")],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip().count("\n") == 0     # one line


def test_eq43_notes_explain_the_amplitudes_only():
    _, checks = paper.example_a(grid=11)
    notes = {c.label: c.note for c in checks}
    assert "amplitudes are those of the 3-point-grid solution" in \
        notes["Eq. 43 amplitudes"]
    delays = notes["Eq. 43 delays [s]"]
    printed = paper.PRINTED["eq43"][1]
    # the printed delays are 1:2:3 multiples of the first...
    assert printed[2] == pytest.approx(2 * printed[1], abs=1e-12)
    assert printed[3] == pytest.approx(3 * printed[1], abs=1e-12)
    assert "1:2:3 multiples of 3.1652 s" in delays
    # ... which the 3-point solution's are not (its delays are shown)
    coarse = cs.minimax_design(paper.spring_mass_dashpot(), grid=3,
                               zero_at_nominal=True, refine=False).shaper
    assert abs(coarse.times[1] - printed[1]) > 0.01
    assert ", ".join(f"{t:.4f}" for t in coarse.times[1:]) in delays
    assert "only the amplitudes are explained" in delays


def test_table1_default_grid_is_representative():
    # The 3-point grid (the box's ends and the nominal, where the Eq. 41
    # design's worst residuals are) designs the filter of the 5-point
    # grid; the command line and paper.table1 share that default.
    default = inspect.signature(paper.table1).parameters["grid"].default
    assert default == 3
    assert main_module._parser().parse_args([]).table1_grid == default
    coarse = paper.table1(simulation=False, repeat=1)["closed_form"]
    fine = paper.table1(grid=5, simulation=False, repeat=1)["closed_form"]
    a, b = coarse["result"].shaper, fine["result"].shaper
    assert abs(a.amplitudes - b.amplitudes).max() < 1e-6
    assert abs(a.times - b.times).max() < 1e-6


def test_paper_figures_legends_show_the_line_styles():
    # The legends keep their place and take the paper's styles.
    designs, _ = paper.example_a(grid=11)
    for _, fig in main_module.figures_a(designs):
        ax = fig.axes[0]
        legend = ax.get_legend()
        drawn = {line.get_label(): line for line in ax.get_lines()}
        texts = [t.get_text() for t in legend.get_texts()]
        assert texts and set(texts) <= set(drawn)
        for handle, text in zip(legend.legend_handles, texts):
            assert handle.get_linestyle() == drawn[text].get_linestyle()
            assert handle.get_linewidth() == drawn[text].get_linewidth()
        assert len({drawn[t].get_linestyle() for t in texts}) == len(texts)
        main_module.plt.close(fig)
