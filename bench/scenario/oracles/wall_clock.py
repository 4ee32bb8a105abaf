"""Whether the bench itself kept the wall clock on a realtime run (a check of the bench).

On the realtime clock the bench's emulated drives, sensors and console send their frames when
the wall clock says so. On a host too busy to keep up they are late, and a correct firmware then
rightly sees a missing drive status or heartbeat, faults, and would be blamed for the host. This
check says when the run cannot be trusted for that reason: the bench may be late by no more than
the tightest deadline a firmware holds the bench's frames to (REQ-SAFE-006: a drive status
missing for 50 ms) less one status cycle. On the virtual clock it has nothing to judge.
"""

from __future__ import annotations

import numpy as np

from bench.canbus.binding import load_binding
from bench.report.results import CheckResult
from bench.requirements import nominal_si
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import not_judged, obj, result
from bench.scenario.record import RunRecord


def status_cycle_s() -> float:
    """The drives' status cycle, the DBC's (through the shipped binding's roles)."""
    binding = load_binding()
    cycle = binding.codec.spec(binding.message("left.handle_x.status.position")).cycle_s
    if not cycle:
        raise ValueError("the DBC gives the drives' status no cycle time")
    return cycle


def max_lag_s() -> float:
    """How late the bench may run on the wall clock before its own frames may miss a deadline:
    the status deadline less one status cycle (a frame due just before it must be in time)."""
    return round(nominal_si("REQ-SAFE-006") - status_cycle_s(), 9)


def wall_clock(record: RunRecord, check: Check) -> CheckResult:
    """The bench's worst lateness on the wall clock against :func:`max_lag_s`."""
    lim = max_lag_s()
    if record.clock != "realtime" or not len(record.lag_s):
        return not_judged(check, "wall_clock: not a realtime run", "ms")
    i = int(np.argmax(record.lag_s))
    worst, at = float(record.lag_s[i]), float(record.lag_t_s[i])
    late = record.lag_t_s[record.lag_s > lim]
    if worst <= lim:
        msg = (
            f"wall_clock: the bench kept the wall clock within {worst * 1e3:.1f} ms "
            f"(worst at t={at:.3f} s) <= {lim * 1e3:g} ms"
        )
    else:
        msg = (
            f"wall_clock: the bench fell {worst * 1e3:.0f} ms behind the wall clock at "
            f"t={at:.3f} s ({len(late)} late 10 ms windows from t={late[0]:.3f} s), more than "
            f"the {lim * 1e3:g} ms its frames may be late: the host was too busy for a realtime "
            f"run, so a timeout the firmware raised then and the timing verdicts are the host's, "
            f"not the firmware's; rerun on a quieter host, or in lockstep on the virtual clock"
        )
    return result(check, worst * 1e3, lim * 1e3, "ms", worst <= lim, msg, t_s=at)


register(
    CheckKind(
        "wall_clock",
        obj("the bench kept the wall clock (realtime runs; a check of the bench)"),
        wall_clock,
        lambda p: (),
        implicit=True,
        of_bench=True,
    ),
)
