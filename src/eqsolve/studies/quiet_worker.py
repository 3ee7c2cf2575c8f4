"""Preloaded into each worker process of the study engine's LocalCluster (dask's
`preload`): dask.distributed's log lines and every Python warning off in that process.

The worker processes share the driver's stderr, which holds eqsolve's lines only: what
a worker would log (its start and stop, a slow event loop on a busy machine, a nanny
killing it at shutdown) is not the user's business, and what goes wrong with a case is
in that case's row. Workers of a --scheduler cluster are not touched: their output is
their operator's.
"""

from __future__ import annotations

import logging
import warnings

LOGGERS = ("distributed", "tornado", "bokeh", "asyncio")


def quiet() -> None:
    for name in LOGGERS:
        logging.getLogger(name).setLevel(logging.CRITICAL + 10)
    # The case's own numerical warnings included: a worker has no stream of its own to
    # print them on, and a case's result is judged by its convergence, not by them.
    warnings.simplefilter("ignore")


def dask_setup(worker) -> None:  # noqa: ARG001 - dask's preload hook
    quiet()


quiet()  # on import, as early as the preload runs
