"""Loaded by pytest before every other conftest and before numpy.

BLAS runs on one thread, as ``studio solve`` runs it (``studio.cli.run``): on a 2-core machine
OpenBLAS's idle threads spin on the core that the suite's other worker (pytest-xdist, which
inherits this setting), the report process or the Dask workers need. An
``OPENBLAS_NUM_THREADS`` already set (``.ci/run``'s second run sets it too) is kept.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
