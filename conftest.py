"""Repository-wide pytest setup, loaded before numpy is imported.

The engine works on stacks of tiny matrices, where multithreaded BLAS
only adds overhead and, on a loaded 2-core machine, oversubscription (the
suite ran 10-30 times slower).  One BLAS thread keeps the tests fast and
their timing-independent results deterministic.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault("MPLBACKEND", "Agg")
