"""The study engine's dask.distributed side: a quiet client for local workers or a
running scheduler, the machine's worker cap, the scheduler address's check.

    open_client(jobs, scheduler)     a Client (a LocalCluster of `jobs` single-threaded
                                     worker processes, or the scheduler at an address)
    quiet_dask()                     dask.distributed silent on this process's stderr
    machine_workers()                the workers this machine can run at once, and why
    check_scheduler_address(address) InputError(--scheduler) for an address not usable
    sigint_blocked()                 SIGINT held off while a LocalCluster starts

Nothing here prints; eqsolve.studies.grid runs the cases on the client it opens.
"""

from __future__ import annotations

import logging
import os
import signal
import warnings
from contextlib import contextmanager

import dask
from dask.distributed import Client, LocalCluster
from distributed.deploy.spec import SpecCluster

from eqsolve import interrupts
from eqsolve.errors import InputError
from eqsolve.studies.grid_summary import CMDLINE

CONNECT_TIMEOUT_S = 20  # to reach a --scheduler ADDRESS


# The loggers dask.distributed and the libraries under it write to stderr with.
DASK_LOGGERS = ("distributed", "tornado", "bokeh", "asyncio")
_SILENT = logging.CRITICAL + 10  # above every level a library logs at


@contextmanager
def quiet_dask():
    """dask.distributed says nothing on this process's stderr while the engine runs.

    What it would say (a worker restarted after its process died, a task marked failed,
    a worker still alive at shutdown and killed, an event loop slowed by a busy machine)
    is either in the row of the case concerned or no business of the user's: a study's
    stderr holds eqsolve's own lines only. Its loggers are set above CRITICAL and its
    Python warnings ignored, and put back as they were on leaving, after the cluster has
    shut down; the worker processes of a LocalCluster are quieted by QUIET_PRELOAD.
    """
    saved = {}
    for name in DASK_LOGGERS:
        lg = logging.getLogger(name)
        saved[name] = lg.level
        lg.setLevel(_SILENT)
    with warnings.catch_warnings():
        for module in DASK_LOGGERS:
            warnings.filterwarnings("ignore", module=rf"{module}(\.|$)")
        try:
            yield
        except BaseException:
            # Interrupted or failed: the tasks and workers given up still report as they
            # are collected (asyncio's "Task exception was never retrieved" of a nanny
            # that did not start); their loggers stay silent
            raise
        else:
            for name, level in saved.items():
                logging.getLogger(name).setLevel(level)


# Run in each worker process of the engine's LocalCluster at its start (dask's preload):
# its stderr is the driver's.
QUIET_PRELOAD = "eqsolve.studies.quiet_worker"

# A dask nanny writes its pre-spawn variables (one BLAS/OpenMP thread, malloc's trim
# threshold) into the os.environ of the process that starts it and never takes them
# back, so after one LocalCluster with dask's defaults in a process (a user's, or a
# test's) every later worker process inherits them, the engine's too. Measured: a
# flexible barge curve solved by such a worker differs from the serial one at solver
# tolerance, and a stability verdict at its trust limit flipped (true against null).
# The values this process had when eqsolve's engine was imported (before it starts any
# cluster) are put back while the engine's own workers are spawned.
_SPAWN_KEYS = tuple(dask.config.get("distributed.nanny.pre-spawn-environ", {}) or ())
_DRIVER_SPAWN_ENV = {k: os.environ.get(k) for k in _SPAWN_KEYS}


def _set_environ(values):
    for k, v in values.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


@contextmanager
def driver_spawn_environ():
    """os.environ's pre-spawn variables as the driver had them, within the block."""
    saved = {k: os.environ.get(k) for k in _DRIVER_SPAWN_ENV}
    _set_environ(_DRIVER_SPAWN_ENV)
    try:
        yield
    finally:
        _set_environ(saved)


@contextmanager
def open_client(jobs, scheduler):
    """A distributed.Client for `jobs` local workers (a LocalCluster, closed on leaving),
    the scheduler at an address, `scheduler` itself when it is a Client (left open), or
    what `scheduler()` returns when it is a callable (a client its caller opens once,
    the first time a case needs solving, and closes). Enter it within quiet_dask."""
    if scheduler is None:
        # The workers' statistical profiler (every 10 ms) serves the dashboard, which is
        # not started; a case is one long CPU-bound call, which it only slows. The
        # workers run in the driver's environment: dask's default caps the BLAS and
        # OpenMP threads of a worker at one (and sets malloc's trim threshold), which
        # changes the rounding of an nlp state at the 1e-14 level, so a worker would not
        # reproduce the serial command, and slowed the nlp stability check's
        # eigenvalue iterations tenfold (docs/studies.md).
        before = set(SpecCluster._instances)
        try:
            with dask.config.set({"distributed.worker.profile.enabled": False,
                                  "distributed.nanny.pre-spawn-environ": {},
                                  "distributed.nanny.environ": {}}), driver_spawn_environ(), \
                    sigint_blocked():
                cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=_SILENT,
                                       preload=[QUIET_PRELOAD])  # fmt: skip
        except BaseException:
            # Ctrl-C while the cluster starts: the half-made cluster is closed here, or
            # dask's own atexit hook would print its traceback on the way out
            for half in set(SpecCluster._instances) - before:
                _close_quietly(half, INTERRUPTED_CLOSE_S)
            raise
        try:
            client = Client(cluster)
        except BaseException:
            _close_quietly(cluster, INTERRUPTED_CLOSE_S)
            raise
        try:
            yield client
        except BaseException:
            # interrupted, or an error: the workers are stopped without waiting for
            # the cases they are solving
            _close_quietly(client, INTERRUPTED_CLOSE_S)
            _close_quietly(cluster, INTERRUPTED_CLOSE_S)
            raise
        else:
            # The client first (it holds no task then), then the workers and the
            # scheduler; all within quiet_dask, whose loggers see the shutdown.
            client.close()
            cluster.close()
    elif isinstance(scheduler, str):
        check_scheduler_address(scheduler)
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError, TypeError) as err:
            raise InputError(CMDLINE, "--scheduler", f"cannot reach a dask scheduler at "
                             f"{scheduler}: {err}") from None  # fmt: skip
        try:
            yield client
        finally:
            client.close()
    elif callable(scheduler):  # a client made on first need, kept by its maker
        yield scheduler()
    else:
        yield scheduler


#: Memory a worker process is counted with when --jobs is capped (a LocalCluster
#: worker solving the bundled model by nlp peaks near 0.6 GB).
MEMORY_PER_WORKER = 1 << 30
#: Address schemes a study can reach without more configuration than the address.
SCHEMES = ("tcp",)


def machine_workers() -> tuple[int, str]:
    """(how many worker processes this machine runs at once, why): the CPUs this
    process may use, and the physical memory at MEMORY_PER_WORKER each."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    why = f"{cpus} CPU{'s' * (cpus != 1)}"
    cap = cpus
    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, OSError, ValueError):
        memory = None
    if memory:
        by_memory = max(1, int(memory // MEMORY_PER_WORKER))
        if by_memory < cap:
            cap = by_memory
            why = (f"{memory / (1 << 30):.1f} GiB of memory at "
                   f"{MEMORY_PER_WORKER / (1 << 30):g} GiB per worker")
    return max(1, cap), why


def check_scheduler_address(address) -> str:
    """The address, or InputError(--scheduler) for a scheme that cannot be used as it
    is: tcp:// or host:port (dask's default tcp); tls:// only with dask's TLS settings
    (distributed.comm.tls.ca-file); ucx:// and others need what eqsolve does not set up."""
    if not isinstance(address, str) or not address.strip():
        raise InputError(CMDLINE, "--scheduler", f"must be an address such as "
                         f"tcp://host:8786, got {address!r}")  # fmt: skip
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    scheme = scheme.lower()
    if scheme == "tls" and dask.config.get("distributed.comm.tls.ca-file", None):
        return address
    if scheme not in SCHEMES:
        why = ("needs a TLS configuration (dask's distributed.comm.tls settings)"
               if scheme == "tls" else "is not supported")
        raise InputError(CMDLINE, "--scheduler", f"the scheme {scheme}:// of {address!r} "
                         f"{why}; give tcp://HOST:PORT")  # fmt: skip
    host, _, port = rest.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(CMDLINE, "--scheduler", f"must be tcp://HOST:PORT, got {address!r}")
    return address


INTERRUPTED_CLOSE_S = 2  # s to close the cluster of an interrupted study


@contextmanager
def sigint_blocked():
    """SIGINT blocked in this thread within the block. A LocalCluster started here
    makes its event-loop thread, and that thread the worker processes, with the mask it
    was made with: the workers never see the Ctrl-C a terminal sends to the whole
    process group (they would print a KeyboardInterrupt traceback each, or fail to
    start); the driver gets it when the block ends, and stops them (_close_quietly)."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _close_quietly(thing, timeout) -> None:
    """Close a Client or cluster, a signal held back and any error dropped: what is
    being closed is already given up. A cluster's worker processes are killed first:
    their cases are abandoned (only the driver writes case folders, so none is left
    half-written), and a worker busy in a solve would hold a graceful close for as long
    as the solve takes."""
    with interrupts.deferred():
        for nanny in list((getattr(thing, "workers", None) or {}).values()):
            try:
                nanny.auto_restart = False  # a killed worker is not to be started again
                pid = nanny.pid
                if pid:
                    os.kill(pid, signal.SIGKILL)
            except (AttributeError, OSError, TypeError):
                pass
        try:
            thing.close(timeout=timeout)
        except BaseException:  # noqa: BLE001 - closing after a failure must not add one
            pass
        if hasattr(thing, "shutdown_on_close"):
            # what is left of it (its scheduler, in this process) goes with the process;
            # dask's atexit hook would otherwise wait 10 s more to close it again
            thing.shutdown_on_close = False
