"""CPU time of the main job, of every example script and of the import.

Goals: ``python -m control_shapers`` and every script of ``examples/``
under 10 s of CPU time each; importing the package on top of
``import control`` adds little (python-control's own import, which
imports SciPy's signal module and matplotlib, is most of what
``import control_shapers`` costs).

Each run is a fresh interpreter (``sys.executable``) in a temporary
folder with the Agg backend and ``OPENBLAS_NUM_THREADS`` as given; its CPU
time (user + system, the child's own and its children's) is read from
``resource.getrusage(RUSAGE_CHILDREN)`` around the run.  The scripts run
round-robin ``--repeat`` times, so that a change of the machine's load
touches all of them alike; the table gives the median CPU time with the
lowest and highest run, and the median wall time.

Usage::

    python benchmarks/bench_scripts.py [--repeat 3] [--threads 1]
        [--only NAME ...]

``--threads default`` leaves ``OPENBLAS_NUM_THREADS`` unset (OpenBLAS's
own default).  The exit status is 0; a script over its goal is marked
``over`` in the table.
"""

import argparse
import os
import pathlib
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
GOAL = 10.0

# The import, twice: python-control alone, then with the package, so that
# the package's own share is the difference of the medians.
IMPORTS = {
    "import control": ["-c", "import control"],
    "import control_shapers": ["-c", "import control_shapers"],
}


def scripts():
    """{name: interpreter arguments} of the main job and every example."""
    runs = {"python -m control_shapers": ["-m", "control_shapers",
                                          "--out", "figures"]}
    for path in sorted(EXAMPLES.glob("*.py")):
        if not path.name.startswith("_"):
            runs[f"examples/{path.name}"] = [str(path), "--out", "figures"]
    return runs


def run_once(args, threads, folder):
    """(CPU seconds, wall seconds) of one fresh interpreter running `args`."""
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(ROOT))
    env.pop("CONTROL_SHAPERS_EXAMPLES_OUT", None)
    if threads == "default":
        env.pop("OPENBLAS_NUM_THREADS", None)
    else:
        env["OPENBLAS_NUM_THREADS"] = threads
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, *args], cwd=folder, env=env,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True, check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} exited with status "
                           f"{proc.returncode}: {proc.stderr[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime
                                                 - before.ru_stime)
    return cpu, wall


def machine(threads):
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            model = next((line.split(":", 1)[1].strip() for line in f
                          if line.startswith("model name")), model)
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"machine: {model}, {os.cpu_count()} cores, load average "
            f"{load:.1f}; OPENBLAS_NUM_THREADS={threads}; python "
            f"{platform.python_version()}")


def measure(runs, repeat, threads):
    """{name: [(cpu, wall), ...]} over `repeat` round-robin passes."""
    times = {name: [] for name in runs}
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(repeat):
            for name, args in runs.items():
                times[name].append(run_once(args, threads, folder))
    return times


def report(times, goals):
    print(f"{'run':<40}{'CPU [s]':>9}  {'[min, max]':<15}{'wall [s]':>9}"
          f"  goal")
    for name, pairs in times.items():
        cpu = [c for c, _ in pairs]
        wall = statistics.median(w for _, w in pairs)
        goal = goals.get(name)
        mark = "" if goal is None else (
            f"< {goal:g} s " + ("ok" if statistics.median(cpu) < goal
                                else "over"))
        spread = f"[{min(cpu):.2f}, {max(cpu):.2f}]"
        print(f"{name:<40}{statistics.median(cpu):>9.2f}  {spread:<15}"
              f"{wall:>9.2f}  {mark}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--threads", default="1",
                        help="OPENBLAS_NUM_THREADS of the runs, or 'default'")
    parser.add_argument("--only", nargs="*", default=None,
                        help="names (or parts of names) of the runs to time")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be >= 1")
    runs = dict(IMPORTS, **scripts())
    if args.only:
        runs = {name: a for name, a in runs.items()
                if any(part in name for part in args.only)}
    print(machine(args.threads))
    times = measure(runs, args.repeat, args.threads)
    report(times, {name: GOAL for name in scripts()})
    if set(IMPORTS) <= set(times):
        own = (statistics.median(c for c, _ in times[
            "import control_shapers"]) - statistics.median(
                c for c, _ in times["import control"]))
        print(f"the package's own import on top of python-control: "
              f"{own:.2f} s of CPU")
    print(machine(args.threads))


if __name__ == "__main__":
    main()
