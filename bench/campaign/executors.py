"""Where the items of a campaign run: picked by a string, as the bus is.

- ``serial``: in this process, one after the other (``bench run -j 1``);
- ``local``: a pool of worker processes on this machine (``bench run -j N``, the default),
  started with ``forkserver`` (``spawn`` where there is none), so no worker inherits a PyBullet
  world or a bus of the parent;
- ``dask://HOST:PORT``: the workers of a dask.distributed scheduler (``--executor``), imported
  only when asked for. Its workers need not share the parent's disk: an item's report files come
  back as bytes.

Every executor takes the items at once (:meth:`CampaignExecutor.start`) and yields their
:class:`~bench.campaign.items.ItemOutcome` as they finish (:meth:`CampaignExecutor.outcomes`);
:meth:`CampaignExecutor.stop` asks the running items to end as a SIGTERM ends a scenario (its
record and log kept, the result "interrupted") and drops the ones not started.
"""

from __future__ import annotations

import contextlib
import logging
import logging.handlers
import multiprocessing
import os
import queue
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from types import TracebackType
from typing import Any

from bench.campaign.items import Item, ItemOutcome, RunOptions, run_item
from bench.errors import BenchError, InputError

log = logging.getLogger(__name__)

#: how long a stopped executor waits for its running items to hand in what they have
STOP_GRACE_S = 60.0
#: progress callback: (item index, simulated seconds so far)
ProgressFn = Callable[[int, float], None]


class CampaignExecutor:
    """The interface: start the items, iterate their outcomes, stop, close (idempotent)."""

    #: whether items run in this process (then a Ctrl-C reaches the running scenario itself)
    in_process = False

    def start(self, items: Sequence[Item], opts: RunOptions, report_dir: Path) -> None:
        raise NotImplementedError

    def outcomes(self, poll_s: float = 0.5) -> Iterator[ItemOutcome | None]:
        """Each item's outcome as it finishes; None every ``poll_s`` without one (a chance to
        look at a stop signal); ends when every item started has finished or was dropped."""
        raise NotImplementedError

    def stop(self) -> None:
        raise NotImplementedError

    def close(self) -> None:
        pass

    def __enter__(self) -> CampaignExecutor:
        return self

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


class SerialExecutor(CampaignExecutor):
    """In this process, in order; ``scenarios`` by item index skip loading the files again."""

    in_process = True

    def __init__(
        self,
        progress: ProgressFn | None = None,
        scenarios: Sequence[Any] = (),
        stop_requested: Callable[[], bool] | None = None,
    ) -> None:
        """``stop_requested``: asked before each item (a SIGTERM between scenarios)."""
        self.progress = progress
        self.scenarios = list(scenarios)
        self.stop_requested = stop_requested
        self._items: list[Item] = []
        self._stopped = False

    def start(self, items: Sequence[Item], opts: RunOptions, report_dir: Path) -> None:
        self._items, self._opts, self._dir = list(items), opts, report_dir

    def outcomes(self, poll_s: float = 0.5) -> Iterator[ItemOutcome | None]:
        for item in self._items:
            if self._stopped or (self.stop_requested is not None and self.stop_requested()):
                return
            scn = self.scenarios[item.index] if item.index < len(self.scenarios) else None
            bar = _bar(self.progress, item.index) if self.progress is not None else None
            yield run_item(item, self._opts, self._dir, progress=bar, scenario=scn)

    def stop(self) -> None:
        self._stopped = True


def _bar(progress: ProgressFn, index: int) -> Callable[[float, float], None]:
    """The runner's progress callback (sim s, timeout s) for item ``index``."""

    def bar(t: float, _limit: float) -> None:
        progress(index, t)

    return bar


# ------------------------------------------------------------------------- the local pool
_worker_stop = threading.Event()
_worker_progress: Any = None


def _on_sigterm(signum: int, frame: Any) -> None:
    _worker_stop.set()


def _worker_init(progress_q: Any, log_q: Any, level: int) -> None:
    """A worker process: its log records go to the parent's bench.log; Ctrl-C is the parent's
    to handle (it sends SIGTERM, which ends the running scenario as interrupted)."""
    global _worker_progress
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm)
    _worker_progress = progress_q
    root = logging.getLogger()
    for h in list(root.handlers):
        root.removeHandler(h)
    root.addHandler(logging.handlers.QueueHandler(log_q))
    root.setLevel(level)


def _pool_item(item: Item, opts: RunOptions, report_dir: str) -> ItemOutcome | None:
    """One item in a pool worker (None: the campaign was stopped before it started)."""
    if _worker_stop.is_set():
        return None
    q = _worker_progress
    last = [0.0]

    def progress(t: float, _limit: float) -> None:
        if q is not None and t - last[0] >= 0.5:
            last[0] = t
            q.put((item.index, t))

    out = run_item(item, opts, report_dir, progress=progress)
    from bench.report.results import Ending

    if out.result.ended is Ending.INTERRUPTED:
        # the SIGTERM went to the scenario (its handler, not ours, was in place): no more items
        _worker_stop.set()
    return out


class LocalExecutor(CampaignExecutor):
    """A process pool of ``jobs`` workers on this machine."""

    def __init__(self, jobs: int, progress: ProgressFn | None = None) -> None:
        if jobs < 1:
            raise InputError(f"-j {jobs}: expected at least one worker")
        self.jobs = jobs
        self.progress = progress
        methods = multiprocessing.get_all_start_methods()
        method = "forkserver" if "forkserver" in methods else "spawn"
        self._ctx: Any = multiprocessing.get_context(method)
        self._progress_q: Any = self._ctx.Queue()
        self._log_q: Any = self._ctx.Queue()
        self._pool: ProcessPoolExecutor | None = None
        self._futures: dict[Future[ItemOutcome | None], Item] = {}
        self._threads: list[threading.Thread] = []
        self._closing = threading.Event()

    def start(self, items: Sequence[Item], opts: RunOptions, report_dir: Path) -> None:
        level = logging.getLogger().getEffectiveLevel()
        self._pool = ProcessPoolExecutor(
            max_workers=min(self.jobs, max(1, len(items))),
            mp_context=self._ctx,
            initializer=_worker_init,
            initargs=(self._progress_q, self._log_q, level),
        )
        for target in (self._pump_progress, self._pump_logs):
            th = threading.Thread(target=target, daemon=True)
            th.start()
            self._threads.append(th)
        for item in items:
            fut = self._pool.submit(_pool_item, item, opts, str(report_dir))
            self._futures[fut] = item

    def _pump_progress(self) -> None:
        while not self._closing.is_set():
            try:
                index, t = self._progress_q.get(timeout=0.2)
            except queue.Empty:
                continue
            except (EOFError, OSError):
                return
            if self.progress is not None:
                self.progress(index, t)

    def _pump_logs(self) -> None:
        while True:
            try:
                record = self._log_q.get(timeout=0.2)
            except queue.Empty:
                if self._closing.is_set():
                    return
                continue
            except (EOFError, OSError):
                return
            logging.getLogger(record.name).handle(record)

    def outcomes(self, poll_s: float = 0.5) -> Iterator[ItemOutcome | None]:
        todo = set(self._futures)
        while todo:
            done, todo = wait(todo, timeout=poll_s, return_when=FIRST_COMPLETED)
            if not done:
                yield None
            for fut in done:
                if fut.cancelled():
                    continue
                try:
                    out = fut.result()
                except Exception as exc:  # a worker died (killed, out of memory): say which
                    item = self._futures[fut]
                    log.error("%s: its worker process failed: %s", item.full_id, exc)
                    raise BenchError(f"{item.full_id}: its worker process failed: {exc}") from exc
                if out is not None:
                    yield out

    def stop(self) -> None:
        """Drop the items not started; SIGTERM to the workers, whose running scenario ends as
        interrupted and still comes back with its record and log."""
        for fut in self._futures:
            fut.cancel()
        pool = self._pool
        procs = dict(getattr(pool, "_processes", None) or {}) if pool is not None else {}
        for pid in procs:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGTERM)

    def close(self) -> None:
        if self._pool is not None:
            pool, self._pool = self._pool, None
            pool.shutdown(wait=True, cancel_futures=True)
        self._closing.set()
        for th in self._threads:
            th.join(timeout=2.0)
        self._threads = []


# ------------------------------------------------------------------------- registry
def dask_executor(address: str, progress: ProgressFn | None = None) -> CampaignExecutor:
    from bench.campaign.dask import DaskExecutor

    return DaskExecutor(address, progress)


def make_executor(
    spec: str | None,
    jobs: int,
    *,
    progress: ProgressFn | None = None,
    scenarios: Sequence[Any] = (),
    items: int = 0,
    stop_requested: Callable[[], bool] | None = None,
) -> CampaignExecutor:
    """``--executor`` spec (None: the local pool, or this process for one worker or item)."""
    if spec is None or spec in ("local", "serial"):
        if spec == "serial" or jobs == 1 or items == 1:
            return SerialExecutor(progress, scenarios, stop_requested)
        return LocalExecutor(jobs, progress)
    if spec.startswith("dask://") or spec.startswith("tcp://"):
        return dask_executor(spec, progress)
    raise InputError(f"--executor {spec}: unknown executor (use local, serial or dask://HOST:PORT)")
