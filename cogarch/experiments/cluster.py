"""The Dask cluster a sweep runs on: a local one on loopback, or a running one by address.

A local cluster listens on 127.0.0.1 only and serves no HTTP pages (the scheduler's
pages show every worker's address, folder and running stack). Reaching a cluster by
address (connection, handshake, client start) is bounded by one limit. The end of a
sweep, by Ctrl-C too, closes the local workers without waiting for their runs (a worker
that does not stop at once is terminated), and keeps distributed's log lines about the
closing connections off the terminal.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import signal
import threading
from collections.abc import Iterator
from typing import Any

import dask
from distributed import Client, LocalCluster

from cogarch.core.errors import CogarchError

__all__ = ["CONNECT_TIMEOUT_S", "SweepError", "dask_client"]

CONNECT_TIMEOUT_S = 10
"""How long a cluster given by address has to answer, handshake and client start included."""
_KILL_TIMEOUT_S = 0.5
"""How long a local worker has to stop before its process is terminated (its run is lost)."""
_CLOSE_TIMEOUT_S = 3.0
"""How long the client and the local scheduler have to close."""


class SweepError(CogarchError):
    """The cluster cannot be reached or started."""


class _BoundedClient(Client):
    """A client whose whole start (connect, handshake, registration) has one time limit.

    distributed bounds only the TCP connect: a port that accepts and never answers would
    hold the client's handshake for ever.
    """

    def start(self, **kwargs: Any) -> None:
        try:
            super().start(callback_timeout=CONNECT_TIMEOUT_S, **kwargs)
        except BaseException:
            with _teardown():
                self.close(timeout=_CLOSE_TIMEOUT_S)
            raise


@contextlib.contextmanager
def dask_client(scheduler: str | None, workers: int | None) -> Iterator[tuple[Any, str]]:
    """A client of the cluster at ``scheduler``, or of a local cluster of ``workers`` processes.

    A local cluster is torn down when the block ends, by error or Ctrl-C too.
    """
    if scheduler is None:
        with _local_cluster(workers or os.cpu_count() or 1) as cluster:
            client = Client(cluster)
            try:
                yield client, str(cluster.scheduler_address)
            finally:
                with _teardown():
                    _close_workers(cluster)
                    client.close(timeout=_CLOSE_TIMEOUT_S)
        return
    if workers is not None:
        raise SweepError(
            "--workers: only for the local cluster; a cluster at --scheduler has its own"
        )
    try:
        client = _BoundedClient(scheduler, timeout=CONNECT_TIMEOUT_S)
    except TimeoutError:  # connected, and then nothing answered the handshake
        raise SweepError(
            f"--scheduler {scheduler}: cannot connect (no Dask scheduler answered within "
            f"{CONNECT_TIMEOUT_S} s)"
        ) from None
    except Exception as exc:  # an unreachable or malformed address: the user's input
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise SweepError(f"--scheduler {scheduler}: cannot connect ({first})") from None
    try:
        yield client, scheduler
    finally:
        with _teardown():
            client.close(timeout=_CLOSE_TIMEOUT_S)


@contextlib.contextmanager
def _local_cluster(workers: int) -> Iterator[Any]:
    """``workers`` processes of one thread, scheduler and workers on 127.0.0.1, no web pages."""
    with dask.config.set({"distributed.scheduler.http.routes": [],
                          "distributed.worker.http.routes": []}):
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address="127.0.0.1:0", scheduler_kwargs={"dashboard": False},
            silence_logs=logging.ERROR,
        )
    try:
        yield cluster
    finally:
        with _teardown():
            cluster.close(timeout=_CLOSE_TIMEOUT_S)


def _close_workers(cluster: Any) -> None:
    """Close the local workers now: a run still going is lost, not waited for.

    Each nanny is closed (not only its worker killed, which it would start again); a
    worker that does not stop at once has its process terminated.
    """

    async def close_all() -> None:
        nannies = list(cluster.workers.values())
        await asyncio.gather(*(n.close(timeout=_KILL_TIMEOUT_S) for n in nannies),
                             return_exceptions=True)

    with contextlib.suppress(Exception):
        cluster.sync(close_all, callback_timeout=_CLOSE_TIMEOUT_S)


@contextlib.contextmanager
def _teardown() -> Iterator[None]:
    """While a cluster closes: its loggers silent, and a second Ctrl-C not cutting it short.

    Errors of the closing itself are dropped: what is left is killed with the process.
    """
    disabled = logging.root.manager.disable
    logging.disable(logging.CRITICAL)  # distributed sets its loggers' levels one by one
    old = {}
    if threading.current_thread() is threading.main_thread():
        for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            if (handler := signal.getsignal(s)) is not None:  # None: not set from Python
                old[s] = handler
                signal.signal(s, signal.SIG_IGN)
    try:
        with contextlib.suppress(Exception):
            yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        logging.disable(disabled)
