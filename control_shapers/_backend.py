"""The command-line job's check of ``MPLBACKEND``, run first of all.

matplotlib validates ``MPLBACKEND`` as it is imported and python-control
imports matplotlib, so with a name matplotlib does not know, ``import
control`` fails inside the package ``__init__``, before
``python -m control_shapers`` reaches its ``__main__``.  The package
``__init__`` imports this module before anything else: run as the
command-line job (``python -m control_shapers`` or the
``control-shapers`` script), the refusal is reported in one line with
exit status 2, as ``__main__`` promises; imported as a library, matplotlib's
own error propagates unchanged.
"""

import os
import sys


def _prog():
    """The command-line job's name if this process runs it, else ''."""
    # While runpy imports the package of "python -m control_shapers",
    # sys.argv[0] is still "-m"; sys.orig_argv keeps the module name.
    argv = list(getattr(sys, "orig_argv", ()))
    names = ("control_shapers", "control_shapers.__main__")
    if sys.argv[:1] == ["-m"] and (
            any(a == "-m" and b in names for a, b in zip(argv, argv[1:]))
            or any(f"-m{name}" in argv for name in names)):
        return "python -m control_shapers"
    script = os.path.splitext(os.path.basename(sys.argv[0] if sys.argv
                                               else ""))[0]
    return script if script == "control-shapers" else ""


def _refuse(error):
    """Exit with status 2 and one line if the command-line job runs (else
    re-raise `error`, matplotlib's refusal of ``MPLBACKEND``)."""
    prog = _prog()
    if not prog or "MPLBACKEND" not in os.environ:
        raise error
    reason = " ".join(str(error).split())
    print(f"{prog}: error: matplotlib refuses MPLBACKEND="
          f"{os.environ['MPLBACKEND']!r} as it is imported (python-control "
          f"imports it, so nothing can run): {reason} (unset it or set it to "
          "Agg)", file=sys.stderr)
    sys.exit(2)


try:
    import matplotlib  # noqa: F401  (the import is the check)
except ValueError as _error:
    _refuse(_error)
