"""A process pool that gives every job a fresh process and a wall-clock deadline.

A mutant may hang, crash the interpreter or leave module state behind, so each job runs in a
process of its own (forked where the platform can, so the bench is imported once) and is killed
when it passes its deadline. At most ``workers`` run at once; results come back in the order
they finish.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import signal
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any


@dataclass
class Job:
    key: Any
    fn: Callable[[Any], Any]
    arg: Any
    timeout_s: float


@dataclass
class Done:
    """A finished job: ``value`` when it returned, else ``failure`` says why not."""

    job: Job
    value: Any = None
    failure: str = ""  # "crash: ...", "timeout: ...", "error: ..."
    wall_s: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.failure


def _context() -> Any:
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def _child(conn: Any, fn: Callable[[Any], Any], arg: Any) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C
    try:
        value = fn(arg)
        conn.send(("ok", value))
    except BaseException:
        conn.send(("error", traceback.format_exc(limit=8)))
    finally:
        conn.close()


def _signal_name(code: int | None) -> str:
    if code is None:
        return "no exit code"
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1)


def run_jobs(jobs: Iterable[Job], workers: int) -> Iterator[Done]:
    """Run ``jobs`` with at most ``workers`` at once; yield each as it ends. ``jobs`` is taken
    one job at a time, when a worker is free.

    Closing the iterator (or Ctrl-C in the parent) kills the jobs still running.
    """
    ctx = _context()
    pending = iter(jobs)  # taken one at a time, as a worker frees up
    running: dict[Any, tuple[Job, Any, float, float]] = {}  # conn -> job, process, t0, deadline
    exhausted = False
    try:
        while not exhausted or running:
            while not exhausted and len(running) < max(1, workers):
                job = next(pending, None)
                if job is None:
                    exhausted = True
                    break
                parent, child = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_child, args=(child, job.fn, job.arg), daemon=True)
                proc.start()
                child.close()  # only the child holds the write end: its exit means EOF here
                t0 = time.monotonic()
                running[parent] = (job, proc, t0, t0 + job.timeout_s)
            if not running:
                break
            now = time.monotonic()
            wait_s = max(0.0, min(d for _, _, _, d in running.values()) - now)
            ready = multiprocessing.connection.wait(list(running), timeout=wait_s)
            now = time.monotonic()
            for conn in ready:
                assert isinstance(conn, multiprocessing.connection.Connection)
                job, proc, t0, _ = running.pop(conn)
                try:
                    status, value = conn.recv()
                except (EOFError, OSError):
                    proc.join(5.0)
                    yield Done(
                        job, failure=f"crash: {_signal_name(proc.exitcode)}", wall_s=now - t0
                    )
                    continue
                finally:
                    conn.close()
                proc.join(10.0)
                if proc.is_alive():
                    proc.kill()
                    proc.join()
                if status == "ok":
                    yield Done(job, value=value, wall_s=now - t0)
                else:
                    last = str(value).strip().splitlines()[-1] if value else "?"
                    yield Done(job, failure=f"error: {last}", wall_s=now - t0)
            for conn in [c for c, (_, _, _, d) in running.items() if d <= now]:
                job, proc, t0, _ = running.pop(conn)
                proc.kill()
                proc.join()
                conn.close()
                yield Done(
                    job,
                    failure=f"timeout: killed after {now - t0:.0f} s of wall time",
                    wall_s=now - t0,
                )
    finally:
        for conn, (_, proc, _, _) in running.items():
            proc.kill()
            proc.join()
            conn.close()
