"""BodyGuards: escorting an operator by multiple robots under limited communication."""

import os

# Each agent plans in one thread, and sweeps run one process per core: OpenBLAS's own worker
# threads (numpy's and scipy's copies each start one per core) would only spin against the
# other processes. Set before numpy is imported, and only when the user has not chosen.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"
