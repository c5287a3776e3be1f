"""Dask clusters for sweeps: a LocalCluster sized to the machine or a scheduler's address
checked to be Dask's before its client reads from it, its dashboard on loopback, and a quiet
shutdown."""

from __future__ import annotations

import contextlib
import difflib
import logging
import os
import socket
import struct

logger = logging.getLogger(__name__)

SERIAL = "serial"  # --scheduler value: run every task in this process, no Dask


def quiet_shutdown() -> None:
    """In a local cluster's worker, once every cell is in: a heartbeat that meets the closed
    scheduler is logged as an ERROR with a traceback, the last thing a user would read."""
    for name in ("distributed.worker", "distributed.core", "distributed.nanny", "distributed.comm"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def in_dask_worker() -> bool:
    """Whether this code runs as a task on a Dask worker."""
    try:
        from distributed import get_worker

        get_worker()
        return True
    except (ImportError, ValueError):
        return False


def one_core_in_a_worker() -> None:
    """On a Dask worker, numba's loops take one thread: the cluster, not numba, spreads the work."""
    if in_dask_worker():
        import numba

        numba.set_num_threads(1)


def disconnect(client) -> None:
    """Close ``client``, and the LocalCluster ``connect`` started for it, quietly."""
    cluster = client.cluster
    if cluster is not None:  # ours: its workers' complaints at the scheduler closing first are noise
        with contextlib.suppress(Exception):
            client.run(quiet_shutdown)
    client.close()
    if cluster is not None:
        cluster.close()


CONNECT_TIMEOUT_S = 5  # how long a scheduler address may take to answer before the sweep gives up


def check_scheduler(scheduler: str) -> None:
    """Refuse a ``--scheduler`` value that is neither ``serial``, ``local`` nor an address."""
    if scheduler in (SERIAL, "local") or "://" in scheduler or ":" in scheduler:
        return
    near = difflib.get_close_matches(scheduler, [SERIAL, "local"], n=1, cutoff=0.6)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    raise ValueError(
        f"--scheduler {scheduler!r} is neither {SERIAL!r}, 'local' nor a scheduler address (tcp://HOST:PORT){hint}"
    )


def connect(scheduler: str | None, workers: int | None, log):
    """A Dask client: on a LocalCluster of ``workers`` processes (None), or connected to the
    scheduler at ``scheduler`` within ``CONNECT_TIMEOUT_S``; a bad address is refused naming
    ``--scheduler``."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError(
            "sweeps on Dask need the 'sweep' extra: pip install 'scenefam[sweep]' (or run with --scheduler serial)"
        ) from None
    if not logger.isEnabledFor(logging.INFO):  # Dask's INFO chatter only with -v
        logging.getLogger("distributed").setLevel(logging.WARNING)
    dashboard = dashboard_address()
    if scheduler is None:
        # workers as Dask starts them (daemonic): render tasks render in the worker's process
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=dashboard,
            silence_logs=logging.WARNING,
        )
        client = Client(cluster)
        if dashboard is not None:
            log(f"Dask dashboard: {client.dashboard_link}")
        return client
    if "://" not in scheduler and ":" not in scheduler:
        near = difflib.get_close_matches(scheduler, [SERIAL], n=1, cutoff=0.6)
        hint = f"; did you mean {SERIAL!r}?" if near else ""
        raise ValueError(
            f"--scheduler {scheduler!r} is neither {SERIAL!r} nor a scheduler address (tcp://HOST:PORT){hint}"
        )
    _answers_as_dask(scheduler)
    try:
        return Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError, MemoryError) as exc:
        raise ValueError(
            f"--scheduler {scheduler}: no Dask scheduler answered within {CONNECT_TIMEOUT_S} s ({exc}); give a "
            f"running scheduler's address, or --scheduler {SERIAL}"
        ) from None


MAX_HANDSHAKE_BYTES = 1 << 20  # a Dask handshake is tens of bytes; a length above this is not Dask's


def _answers_as_dask(scheduler: str) -> None:
    """Refuse a TCP address whose service is not a Dask scheduler, before Dask's client reads
    from it: a Dask server speaks first, a message whose first 8 bytes are its small length, so
    a silent service (a web server) would hang the client and a talking one (ssh) be read as a
    message of exabytes."""
    from distributed.comm import parse_address, parse_host_port

    scheme, location = parse_address(scheduler)
    if scheme != "tcp":
        return
    host, port = parse_host_port(location)
    head = b""
    try:
        with socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S) as sock:
            while len(head) < 8 and (piece := sock.recv(8 - len(head))):
                head += piece
    except TimeoutError:
        problem = f"it sent nothing within {CONNECT_TIMEOUT_S} s, as a Dask scheduler would at once"
    except OSError:
        return  # nothing listens there: Dask's client says so in its own words
    else:
        length = struct.unpack("<Q", head)[0] if len(head) == 8 else None
        if length is not None and length <= MAX_HANDSHAKE_BYTES:
            return
        problem = "it closed the connection" if not head else f"it answered {head[:8]!r}, not Dask's handshake"
    raise ValueError(
        f"--scheduler {scheduler}: not a Dask scheduler ({problem}); give a running scheduler's address "
        f"(dask scheduler prints it), or --scheduler {SERIAL}"
    )


def dashboard_address() -> str | None:
    """Where the local cluster's dashboard listens: this machine only, never every interface."""
    try:
        import bokeh  # noqa: F401  (Dask's dashboard needs it)
    except ImportError:
        return None
    return "127.0.0.1:0"  # loopback only, as the link it prints says; any free port
