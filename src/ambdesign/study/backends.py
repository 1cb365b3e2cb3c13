"""Run a study's chunks: in-process, on a local Dask cluster, or on an existing one.

The unit of work is :func:`ambdesign.study.evaluate.evaluate_chunk` of one
chunk index; every backend runs the same function on the same chunks and the
results are put back in chunk order, so the sample table is identical on any
backend and worker count. Dask (``dask.distributed``) is imported only for
``workers``/``scheduler``: the embedded path needs no cluster.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from ambdesign.study.evaluate import ChunkResult, evaluate_chunk
from ambdesign.study.schema import Study

Progress = Callable[[int, int], None]


def run_chunks(
    study: Study,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
) -> list[ChunkResult]:
    """Evaluate every chunk of a study.

    Parameters
    ----------
    study : Study
    workers : int, optional
        Start a ``dask.distributed.LocalCluster`` of this many single-threaded
        worker processes for the run (closed afterwards).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``) to submit to.
    progress : callable, optional
        ``progress(done, total)`` after every chunk.

    Returns
    -------
    list of ChunkResult
        In chunk order.
    """
    total = study.chunks
    if workers is None and scheduler is None:
        out = []
        for k in range(total):
            out.append(evaluate_chunk(study, k))
            if progress is not None:
                progress(k + 1, total)
        return out
    return _run_dask(study, workers=workers, scheduler=scheduler, progress=progress)


def _run_dask(
    study: Study, *, workers: int | None, scheduler: str | None, progress: Progress | None
) -> list[ChunkResult]:
    with dask_client(workers=workers, scheduler=scheduler) as client:
        return run_on_client(client, study, progress=progress)


@contextmanager
def dask_client(*, workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """A ``dask.distributed.Client`` on a new LocalCluster (``workers``) or a running scheduler.

    The one way a study or a design synthesis (which submits a population per
    generation to the same client) reaches Dask; the client, and a cluster
    started here, are closed on leaving.

    Raises
    ------
    AmbDesignError
        dask.distributed is not installed, or the scheduler cannot be reached.
    """
    from ambdesign.errors import AmbDesignError

    try:
        from dask.distributed import Client
    except ImportError:
        raise AmbDesignError(
            "--workers/--scheduler: expected dask.distributed to be installed "
            "(pip install 'ambdesign[study]'), instead received an ImportError"
        ) from None
    cluster = None
    try:
        if scheduler is not None:
            client = connect(Client, scheduler)
        else:
            assert workers is not None
            cluster = local_cluster(workers)
            client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


#: schemes of a Dask scheduler address this tool connects to (``inproc://`` is one process's own)
SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss")
#: seconds to connect to a scheduler and to receive its first answer
SCHEDULER_TIMEOUT = 5.0
_HOST = re.compile(r"^(?:[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?\.)*[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}"
                   r"[A-Za-z0-9])?$|^\[[0-9A-Fa-f:.]+\]$")


def scheduler_address(text: str) -> tuple[str, str, int]:
    """``(scheme, host, port)`` of a Dask scheduler address, validated (an AmbDesignError, exit 2).

    ``tcp://host:8786`` (also ``tls``, ``ws``, ``wss``), or ``host:port`` for tcp; the port
    defaults to Dask's 8786.
    """
    from urllib.parse import urlsplit

    from ambdesign.errors import AmbDesignError
    from ambdesign.io import excerpt

    def bad(why: str) -> AmbDesignError:
        return AmbDesignError(
            f"--scheduler: expected a Dask scheduler address such as tcp://host:8786 ({why}), "
            f"instead received {excerpt(text)}"
        )

    if len(text) > 300 or not text.strip():
        raise bad("at most 300 characters")
    parts = urlsplit(text if "://" in text else f"tcp://{text}")
    if parts.scheme not in SCHEDULER_SCHEMES:
        raise bad(f"scheme {', '.join(s + '://' for s in SCHEDULER_SCHEMES)}")
    if parts.path not in ("", "/") or parts.query or parts.fragment or parts.username or parts.password:
        raise bad("a host and a port, nothing more")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        raise bad("a port from 1 to 65535") from None
    if not host or not _HOST.match(host if ":" not in host else f"[{host}]"):
        raise bad("a host name or an IP address")
    return parts.scheme, host, port or 8786


def connect(client_class: Any, address: str) -> Any:
    """A Dask client of the scheduler at ``address``, connected and answering within
    :data:`SCHEDULER_TIMEOUT` (a clear AmbDesignError otherwise, never a hang or a traceback).

    The TCP connection is tried first with the timeout; then the client is made in a helper
    thread, abandoned when the scheduler does not answer in time (a server that accepts and
    never answers would otherwise hold the run long past Dask's own timeout).
    """
    import socket
    import threading

    from ambdesign.errors import AmbDesignError
    from ambdesign.io import excerpt

    scheme, host, port = scheduler_address(address)
    shown = excerpt(address)
    target = f"{scheme}://{f'[{host}]' if ':' in host else host}:{port}"
    try:
        socket.create_connection((host, port), timeout=SCHEDULER_TIMEOUT).close()
    except OSError as exc:
        raise AmbDesignError(
            f"--scheduler: expected a reachable Dask scheduler, instead received {shown} "
            f"({exc.strerror or type(exc).__name__})"
        ) from None
    box: dict[str, Any] = {}

    def make() -> None:
        try:
            box["client"] = client_class(target, timeout=f"{SCHEDULER_TIMEOUT:g}s")
        except Exception as exc:
            box["error"] = exc

    t = threading.Thread(target=make, name="ambdesign-scheduler-connect", daemon=True)
    t.start()
    t.join(2 * SCHEDULER_TIMEOUT)
    if t.is_alive():
        raise AmbDesignError(
            f"--scheduler: expected a Dask scheduler answering within {2 * SCHEDULER_TIMEOUT:g} s, "
            f"instead {shown} accepted the connection and did not answer"
        )
    if "error" in box:
        err = box["error"]
        raise AmbDesignError(
            f"--scheduler: expected a Dask scheduler, instead {shown} answered otherwise "
            f"({type(err).__name__}: {excerpt(str(err), 80)})"
        )
    return box["client"]


def local_cluster(workers: int) -> Any:
    """A ``dask.distributed.LocalCluster`` of ``workers`` single-threaded worker processes.

    Dask sets ``MALLOC_TRIM_THRESHOLD_`` in its workers (to hand freed memory
    back to the OS); glibc then also fixes its mmap threshold, so a chunk's
    many large temporary arrays are mapped and faulted in afresh each time:
    20-25 % slower than in-process (docs/studies.md). A study's memory is
    bounded by its chunks, so the workers started here keep glibc's defaults
    and only Dask's one-thread settings (``OMP_NUM_THREADS=1`` ...).
    """
    import dask
    from dask.distributed import LocalCluster

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        # the scheduler's HTTP server on a free port: ``dashboard_address=None`` still takes the
        # default 8787, and with another cluster there (a second study, a colleague's) the
        # "port in use" warning is an error in the CLI, so the study failed to start
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")


def run_on_client(client: Any, study: Study, *, progress: Progress | None = None) -> list[ChunkResult]:
    """Evaluate every chunk on a connected ``dask.distributed.Client``; results in chunk order.

    The study is scattered to every worker once; each chunk is one task
    (:func:`~ambdesign.study.evaluate.evaluate_chunk`), collected as it completes.
    """
    from dask.distributed import as_completed

    shared = client.scatter(study, broadcast=True)
    futures = {client.submit(evaluate_chunk, shared, k, pure=False): k for k in range(study.chunks)}
    out: dict[int, ChunkResult] = {}
    for fut in as_completed(futures):
        out[futures[fut]] = fut.result()
        if progress is not None:
            progress(len(out), study.chunks)
    return [out[k] for k in range(study.chunks)]
