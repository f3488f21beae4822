"""Where the runs of a suite or a sweep go: a local pool of processes, or a Dask cluster.

`executor(spec, workers)` gives a concurrent.futures.Executor and a line that describes it:

- None or "local": a pool of `workers` processes on this machine.  Processes rather than
  threads: each run is an sph2d process (threads would do for that) plus its Python
  analysis (h5py, pandas, numpy), which holds the GIL and h5py's global lock, so threads
  would serialise the analyses of concurrent runs; and a process receives its unit pickled,
  from a fresh interpreter (spawn), exactly as a Dask worker does, so what runs here runs on
  a cluster.
- "dask://HOST:PORT": the Dask scheduler at tcp://HOST:PORT, through
  distributed.Client(address).get_executor().  Its workers need the same install (sphval
  importable, the same sph2d build through SPH2D_BUILD or PATH) and, on other machines, a
  shared file system at the same path for the run directories: the submitter names each
  run's directory, the worker writes it and the submitter reads it back for the report.

Each unit submitted is `run.execute(case, resolution, sets, plugins, threads, out_dir,
False, force)`: a module-level function and plain arguments (str, dict, int, bool), so it
pickles by reference and imports on a worker.  The thread count of a run is always a
number (never "all cores", which would depend on the worker's machine), so the same inputs
give the same bits whatever the executor.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import socket
import threading
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union
from urllib.parse import urlsplit

from sphval.errors import InputError, SphvalError

if TYPE_CHECKING:  # sphval.run (pandas, h5py) is imported when a job is submitted: `sphval --help` stays quick
    from sphval import run as runmod

# sph2d threads per run, and so the local pool's size, for the suite and sweeps: measured on
# this project's 2-core machines (docs/validation.md, "Sweeps and executors")
DEFAULT_THREADS = 1
CONNECT_TIMEOUT = 5.0  # seconds to reach a Dask scheduler, and then to see a worker
SPEC_FORMS = "'local' or 'dask://HOST:PORT'"

ExecutorArg = Union[None, str, cf.Executor]


def cores() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def threads_per_run(threads: Optional[int]) -> int:
    """sph2d threads of each run: the number given, else DEFAULT_THREADS."""
    t = DEFAULT_THREADS if threads is None else threads
    if t < 1:
        raise InputError(f"--threads wants a whole number >= 1, not {t}")
    return t


def pool_size(workers: Optional[int], threads: Optional[int] = None) -> int:
    """The local pool's size: the number given, else as many runs as fill the cores at
    `threads` sph2d threads each."""
    if workers is None:
        return max(1, cores() // threads_per_run(threads))
    if workers < 1:
        raise InputError(f"--workers wants a whole number >= 1, not {workers}")
    return workers


def dask_address(spec: Optional[str]) -> Optional[str]:
    """The scheduler address (tcp://HOST:PORT) of a dask:// spec, None for the local pool;
    InputError naming the spec for anything else."""
    if spec is None or spec == "local":
        return None
    parts = urlsplit(spec)
    try:
        port = parts.port
    except ValueError as e:  # a port that is no number, or out of range
        raise InputError(f"--executor {spec}: {e}; expected {SPEC_FORMS}") from None
    if parts.scheme != "dask" or not parts.hostname or port is None or parts.path not in ("", "/"):
        raise InputError(f"--executor {spec}: expected {SPEC_FORMS}")
    host = f"[{parts.hostname}]" if ":" in parts.hostname else parts.hostname
    return f"tcp://{host}:{port}"


def executor(spec: Optional[str] = None, workers: Optional[int] = None,
             threads: Optional[int] = None) -> Tuple[cf.Executor, str]:
    """(executor, description) for `spec` (module docstring).  `workers` sizes the local pool
    (default: pool_size() for runs of `threads` threads); a Dask cluster's workers are its
    own.  InputError for a bad spec, an unreachable scheduler or one without workers."""
    address = check(spec, workers, threads)
    if address is None:
        n = pool_size(workers, threads)
        pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"))
        return pool, f"local pool of {n} process{'es' if n > 1 else ''}"
    return _dask(spec, address)


def check(ex: ExecutorArg = None, workers: Optional[int] = None, threads: Optional[int] = None) -> Optional[str]:
    """The options' errors before anything is built or connected (InputError): a spec of
    the wrong form, a pool size below 1, --workers with a cluster.  The scheduler's address
    for a dask:// spec, else None."""
    if isinstance(ex, cf.Executor):
        return None
    address = dask_address(ex)
    if address is None:
        pool_size(workers, threads)
    elif workers is not None:
        raise InputError(f"--workers {workers}: sizes the local pool; the cluster at {address} has workers of "
                         "its own (`dask worker ADDRESS --nworkers N`)")
    return address


class _ClusterExecutor(cf.Executor):
    """A Dask client's executor (every task impure: runs write files) that closes the client
    when shut down."""

    def __init__(self, client):
        self._client = client
        self._inner = client.get_executor(pure=False)

    def submit(self, fn, /, *args, **kwargs):
        """Schedules fn(*args, **kwargs) on the cluster; a concurrent.futures.Future."""
        return self._inner.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Waits for (or cancels) the submitted tasks, then closes the client."""
        self._inner.shutdown(wait=wait and not cancel_futures)
        self._client.close()


def _reachable(spec: str, address: str) -> None:
    """InputError with the system's reason (refused, no such host, timed out) when nothing
    listens at `address`: the Dask client itself only says that it timed out."""
    parts = urlsplit(address)
    try:
        socket.create_connection((parts.hostname, parts.port), timeout=CONNECT_TIMEOUT).close()
    except OSError as e:
        reason = e.strerror or str(e) or type(e).__name__
        raise InputError(f"--executor {spec}: cannot reach the Dask scheduler at {address}: {reason}") from None


def _connect(spec: str, address: str, client_class):
    """A Client of the scheduler at `address`, or InputError within 2 CONNECT_TIMEOUT: the
    client's own timeout bounds its connection, not the handshake after it (a listener that
    never answers, not a Dask scheduler, holds it for ever), so it connects in a thread of
    its own that is left behind when it takes too long."""
    box: Dict[str, object] = {}

    def attempt() -> None:
        try:
            box["client"] = client_class(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except Exception as e:  # OSError, TimeoutError, a protocol error: all are reported
            box["error"] = e

    thread = threading.Thread(target=attempt, name="sphval-dask-connect", daemon=True)
    thread.start()
    thread.join(2 * CONNECT_TIMEOUT)
    if thread.is_alive():
        raise InputError(f"--executor {spec}: {address} accepts connections but gives no Dask handshake in "
                         f"{2 * CONNECT_TIMEOUT:g} s (is a Dask scheduler listening there?)")
    if "error" in box:
        e = box["error"]
        raise InputError(f"--executor {spec}: cannot connect to the Dask scheduler at {address} "
                         f"({type(e).__name__}: {e})")
    return box["client"]


def _dask(spec: str, address: str) -> Tuple[cf.Executor, str]:
    """Connects to the scheduler at `address` within CONNECT_TIMEOUT and waits as long for a
    worker."""
    from distributed import Client  # imported only for a cluster: it is slow to import

    _reachable(spec, address)
    client = _connect(spec, address, Client)
    try:
        client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as e:
        client.close()
        raise InputError(f"--executor {spec}: the Dask scheduler at {address} has no worker after "
                         f"{CONNECT_TIMEOUT:g} s (start some: `dask worker {address}`)") from None
    nthreads = client.nthreads()
    return _ClusterExecutor(client), (f"Dask cluster at {address} ({len(nthreads)} workers, "
                                      f"{sum(nthreads.values())} task threads)")


@contextlib.contextmanager
def using(ex: ExecutorArg = None, workers: Optional[int] = None,
          threads: Optional[int] = None) -> Iterator[Tuple[cf.Executor, str]]:
    """(executor, description) for the duration of a with block.  `ex` is a spec (shut down
    at the end; its pending tasks cancelled when the block raises) or an Executor the
    caller made (left open)."""
    if isinstance(ex, cf.Executor):
        yield ex, f"the caller's {type(ex).__name__}"
        return
    pool, description = executor(ex, workers, threads)
    try:
        yield pool, description
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


@dataclass(frozen=True)
class Job:
    """One run to submit: the arguments of run.execute, its directory always named."""

    case: str
    resolution: str
    sets: Dict[str, str] = field(default_factory=dict)
    plugins: Dict[str, str] = field(default_factory=dict)
    threads: int = DEFAULT_THREADS
    out_dir: str = ""
    force: bool = False
    label: str = ""

    def submit(self, ex: cf.Executor) -> cf.Future:
        """run.execute of this job on `ex` (no progress: concurrent runs' lines would mix)."""
        from sphval import run as runmod

        return ex.submit(runmod.execute, self.case, self.resolution, dict(self.sets), dict(self.plugins),
                         self.threads, self.out_dir, False, self.force)


def outcome(r: runmod.Run) -> str:
    """One line on a finished run: status, metrics passed, solver time."""
    passed = int(r.metrics["passed"].sum())
    wall = r.provenance.get("wall_time_s")
    took = f", sph2d {float(wall):.3g} s" if isinstance(wall, (int, float)) else ""
    return (f"{r.status}{' (not run again)' if r.skipped else ''}, {passed}/{len(r.metrics)} metrics pass"
            f"{took} -> {r.dir}")


def _distinct(jobs: Sequence[Job]) -> None:
    """InputError when two jobs would write one directory (concurrent runs must not)."""
    seen: Dict[str, Job] = {}
    for job in jobs:
        if not job.out_dir:
            raise InputError(f"{job.label or job.case}: a submitted run needs its directory named")
        key = os.path.abspath(job.out_dir)
        if key in seen:
            raise InputError(f"{seen[key].label or seen[key].case} and {job.label or job.case} would both "
                             f"write {key}")
        seen[key] = job


def run_all(jobs: Sequence[Job], ex: cf.Executor, title: str = "run",
            say: Callable[[str], None] = lambda s: print(s, flush=True)) -> List[runmod.Run]:
    """Submits every job to `ex` at once and returns their Runs in the jobs' order, saying
    each one's outcome as it finishes.  A failure to run a job (a lost worker, sph2d missing
    on a worker) is a SphvalError naming the job; the jobs not yet finished are cancelled."""
    _distinct(jobs)
    futures = {job.submit(ex): k for k, job in enumerate(jobs)}
    runs: List[Optional[runmod.Run]] = [None] * len(jobs)
    try:
        for done, fut in enumerate(cf.as_completed(futures), 1):
            k = futures[fut]
            runs[k] = _result(fut, jobs[k])
            say(f"== {title} {done}/{len(jobs)}: {jobs[k].label}\n   {outcome(runs[k])}")
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return runs  # type: ignore[return-value]


def _result(fut: cf.Future, job: Job) -> runmod.Run:
    """The Run of a finished future; its failure as a SphvalError that names the job."""
    try:
        return fut.result()
    except SphvalError as e:
        raise type(e)(f"{job.label or job.case}: {e}") from None
    except Exception as e:  # the executor's own failure: a worker died, a task was lost
        raise SphvalError(f"{job.label or job.case} in {job.out_dir}: the executor failed "
                          f"({type(e).__name__}: {e})") from None
