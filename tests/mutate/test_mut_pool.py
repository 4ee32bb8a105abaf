"""The process pool: a value comes back, a crash and a hang are named, never left running."""

from __future__ import annotations

import faulthandler
import os
import signal
import time

from bench.mutate.pool import Job, run_jobs


def _square(x: int) -> int:
    return x * x


def _segfault(_: object) -> None:
    faulthandler.disable()  # pytest's traceback dump is not the point here
    os.kill(os.getpid(), signal.SIGSEGV)


def _hang(_: object) -> None:
    time.sleep(60)


def _raise(_: object) -> None:
    raise ValueError("bad mutant")


def test_jobs_return_values_crashes_errors_and_timeouts() -> None:
    jobs = [
        Job("square", _square, 7, 30.0),
        Job("segv", _segfault, None, 30.0),
        Job("hang", _hang, None, 1.0),
        Job("raise", _raise, None, 30.0),
    ]
    t0 = time.monotonic()
    done = {d.job.key: d for d in run_jobs(jobs, workers=2)}
    assert time.monotonic() - t0 < 20.0
    assert done["square"].ok and done["square"].value == 49
    assert done["segv"].failure == "crash: killed by SIGSEGV"
    assert done["hang"].failure.startswith("timeout: killed after 1 s")
    assert done["raise"].failure == "error: ValueError: bad mutant"
