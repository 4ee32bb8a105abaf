"""Campaigns: many scenario runs at once, on one machine or many.

A campaign is a list of :class:`Item` (a scenario by file and id, with the run's
:class:`RunOptions`) handed to an executor picked by a string (:func:`make_executor`): this
process, a local process pool (``bench run -j N``) or a dask.distributed cluster
(``--executor dask://HOST:PORT``). Each item runs as ``bench run`` runs it
(:func:`run_item`); the parent adds the outcomes to its report in the listed order, so a
parallel run's output, report and exit code are those of a serial one. ``--shard K/N`` takes a
stable share of the items (:func:`parse_shard`); ``bench show DIR1 DIR2 ...`` merges the
shards' reports. ``bench mutate`` can hand its mutant runs to the same executors.
"""

from bench.campaign.executors import (
    CampaignExecutor,
    LocalExecutor,
    SerialExecutor,
    make_executor,
)
from bench.campaign.items import (
    Item,
    ItemOutcome,
    RunOptions,
    items_of,
    parse_shard,
    run_item,
    scenario_of,
)
from bench.campaign.progress import Progress

__all__ = [
    "CampaignExecutor",
    "Item",
    "ItemOutcome",
    "LocalExecutor",
    "Progress",
    "RunOptions",
    "SerialExecutor",
    "items_of",
    "make_executor",
    "parse_shard",
    "run_item",
    "scenario_of",
]
