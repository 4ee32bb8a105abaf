"""Executors by string; a stop asked between scenarios starts no further one."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.campaign import Item, LocalExecutor, RunOptions, SerialExecutor, make_executor
from bench.campaign.items import in_shard, parse_shard
from bench.errors import InputError

RUNS = Path(__file__).resolve().parents[1] / "scenario" / "runs"


def test_the_executor_is_picked_by_its_string() -> None:
    assert isinstance(make_executor(None, 1), SerialExecutor)
    assert isinstance(make_executor("serial", 4), SerialExecutor)
    assert isinstance(make_executor(None, 2, items=1), SerialExecutor)  # one item: no pool
    pool = make_executor("local", 2, items=3)
    assert isinstance(pool, LocalExecutor)
    pool.close()
    with pytest.raises(InputError, match="unknown executor"):
        make_executor("ray://x", 2)


def test_a_stop_between_scenarios_starts_no_further_one(tmp_path: Path) -> None:
    items = [Item(0, "short_sync", str(RUNS / "short_sync.yaml"), 1, 120.0)]
    ex = SerialExecutor(stop_requested=lambda: True)
    ex.start(items, RunOptions(), tmp_path)
    assert list(ex.outcomes()) == []
    assert not any(tmp_path.iterdir())  # nothing ran, nothing written


def test_shards_cover_every_item_once() -> None:
    n = 4
    shards = [[i for i in range(17) if in_shard(i, (k, n))] for k in range(1, n + 1)]
    assert sorted(i for s in shards for i in s) == list(range(17))
    assert max(map(len, shards)) - min(map(len, shards)) <= 1
    assert parse_shard("3/4") == (3, 4)
