"""``--executor dask://HOST:PORT``: a campaign's items on the workers of a dask.distributed
scheduler (``pip install 'crawl-bench[campaign]'``; start ``dask scheduler`` on one machine and
``dask worker HOST:PORT`` on each of the others, each with the bench installed).

An item runs on a worker exactly as in a local worker process (:func:`run_item`), into a
temporary directory whose files come back as bytes, so the workers need no shared disk. Results
are the same as a local run of the same items and seeds: the same scenario, seed and firmware
give the same CAN log wherever they run.
"""

from __future__ import annotations

import logging
import time
import uuid
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from bench.campaign.executors import CampaignExecutor, ProgressFn
from bench.campaign.items import Item, ItemOutcome, RunOptions, run_item, write_files
from bench.errors import BenchError, InputError

log = logging.getLogger(__name__)

#: how long to wait for the scheduler to answer
CONNECT_S = 10.0


def _remote_item(item: Item, opts: RunOptions) -> ItemOutcome:
    """One item on a Dask worker (a thread of it: no signal handlers there)."""
    return run_item(item, opts, None, sigterm=False)


class DaskExecutor(CampaignExecutor):
    """Items as futures of a ``distributed.Client`` connected to ``address``."""

    def __init__(self, address: str, progress: ProgressFn | None = None) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise InputError(
                f"--executor {address}: dask.distributed is not installed "
                "(pip install 'crawl-bench[campaign]')"
            ) from None
        self.address = "tcp://" + address.split("://", 1)[1]
        self.progress = progress
        try:
            self._client: Any = Client(self.address, timeout=CONNECT_S, set_as_default=False)
        except OSError as exc:
            raise BenchError(f"--executor {address}: no Dask scheduler there: {exc}") from None
        self._futures: dict[Any, Item] = {}
        self._report_dir: Path | None = None

    def start(self, items: Sequence[Item], opts: RunOptions, report_dir: Path) -> None:
        self._report_dir = report_dir
        for item in items:
            fut = self._client.submit(_remote_item, item, opts, pure=False, key=_key(item))
            self._futures[fut] = item

    def outcomes(self, poll_s: float = 0.5) -> Iterator[ItemOutcome | None]:
        todo = set(self._futures)
        while todo:
            done = {f for f in todo if f.done()}
            if not done:
                time.sleep(poll_s)
                yield None
                continue
            todo -= done
            for fut in done:
                item = self._futures[fut]
                if fut.status == "cancelled":
                    continue
                try:
                    out: ItemOutcome = fut.result()
                except Exception as exc:
                    raise BenchError(f"{item.full_id}: failed on the Dask worker: {exc}") from exc
                if out.files and self._report_dir is not None:
                    write_files(self._report_dir, out.files)
                    out.files = None
                yield out

    def stop(self) -> None:
        """Cancel every item not finished (a running one ends on its worker unseen)."""
        self._client.cancel([f for f in self._futures if not f.done()])

    def close(self) -> None:
        client, self._client = self._client, None
        if client is not None:
            client.close()


def _key(item: Item) -> str:
    return f"bench-{item.index}-{item.full_id}-{uuid.uuid4().hex[:8]}"
