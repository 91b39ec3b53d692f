"""Helpers shared by the example scripts: where figures go, and saving.

Every example writes its figures as PNG files into the folder given by
``--out DIR``, else the environment variable ``CONTROL_SHAPERS_EXAMPLES_OUT``,
else the current directory.  The scripts never open a window (no
``plt.show()``): they run unattended in the test suite.
"""

import argparse
import os

import matplotlib

if "MPLBACKEND" not in os.environ:
    matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402


def output_dir(description):
    """Parse ``--out`` and return the (created) output folder."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "--out", default=os.environ.get("CONTROL_SHAPERS_EXAMPLES_OUT", "."),
        help="folder for the PNG figures (default: $CONTROL_SHAPERS_"
             "EXAMPLES_OUT or the current directory)")
    out = parser.parse_args().out
    os.makedirs(out, exist_ok=True)
    return out


def save(cplt_or_fig, out, name):
    """Save a figure (or a ct.ControlPlot's figure) as ``out/name``."""
    fig = getattr(cplt_or_fig, "figure", cplt_or_fig)
    path = os.path.join(out, name)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    print(f"wrote {path}")
    return path
