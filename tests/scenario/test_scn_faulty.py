"""Every oracle can fail: deliberately faulty firmwares make short scenarios fail, naming the
check that caught them; the reference firmware passes the same scenarios."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.report.results import ScenarioResult
from bench.scenario import load_scenario
from bench.scenario.runner import run_scenario

RUNS = Path(__file__).parent / "runs"


def _run(name: str, firmware: str) -> ScenarioResult:
    [scenario] = load_scenario(RUNS / f"{name}.yaml")
    return run_scenario(scenario, firmware=firmware)


@pytest.mark.parametrize(
    "name", ["short_alternating", "short_sync", "short_estop", "short_force_cap"]
)
def test_the_reference_firmware_passes(name: str) -> None:
    result = _run(name, "reference")
    failed = "; ".join(c.describe() for c in result.failed_checks)
    assert result.passed, f"{result.ended.value} {result.error} {failed}"


CASES = [
    # (faulty firmware, scenario, the check that must fail, a fragment of its message)
    ("ignores_estop", "short_estop", "reaction.estop", "estop"),
    ("sync_for_alternating", "short_alternating", "phase", "expected 180"),
    ("past_rom", "short_alternating", "range_of_motion", "outside"),
    ("stale_counter", "short_sync", "e2e", "counter"),
    ("wrong_crc", "short_sync", "e2e", "crc"),
    ("wrong_scaling", "short_sync", "tracking", "q_pred"),
    ("no_heartbeat", "short_sync", "cycle_times", "Controller_Heartbeat"),
]


@pytest.mark.parametrize(("fault", "name", "check", "fragment"), CASES)
def test_a_faulty_firmware_fails_the_check_that_catches_it(
    fault: str, name: str, check: str, fragment: str
) -> None:
    result = _run(name, f"faulty:{fault}")
    failed = {c.name: c for c in result.failed_checks}
    print(f"\nfaulty:{fault} on {name}: " + "; ".join(c.describe() for c in failed.values()))
    assert not result.passed
    matching = [c for n, c in failed.items() if n == check or n.startswith(check + ".")]
    assert matching, f"{check} did not fail; failed: {sorted(failed)}"
    assert any(fragment in c.describe() for c in matching), [c.describe() for c in matching]
    assert all(c.line is not None for c in matching), "a failure names its YAML line"
