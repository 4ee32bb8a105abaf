"""One protocol layer: only bench/protocol and the CAN stack name the DBC; the rest, reference
controller included, runs unchanged on a firmware team's DBC with its own binding."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import cantools
import pytest

from bench.canbus.binding import default_binding_path
from bench.canbus.codec import default_dbc_path
from bench.scenario import load_scenario
from bench.scenario.runner import ScenarioRun

ROOT = Path(__file__).resolve().parents[2]
#: the layers allowed to name the shipped DBC: the protocol layer and the CAN stack under it
PROTOCOL_LAYER = ("protocol", "canbus")
#: strings that equal a signal's name but mean something else there, with why
NOT_THE_DBC = {
    ("bench/report/html.py", "EStopLatched"): "a state's colour in the timeline, by State name",
    ("bench/report/html.py", "CRC"): "the word in a frame's protection label",
    ("bench/nodes/__init__.py", "NodeState"): "the enum's name in __all__",
}
#: a scenario that boots, sets up, crawls, loses the HMI, faults and is reset
SCENARIO = ROOT / "scenarios" / "safety" / "hmi_heartbeat_sync.yaml"


def _dbc_names() -> tuple[set[str], set[str]]:
    db = cantools.database.load_file(default_dbc_path())
    return {m.name for m in db.messages}, {s.name for m in db.messages for s in m.signals}


def _all_names(tree: ast.Module) -> set[int]:
    """The ids of the string constants listed in ``__all__`` (names of Python objects)."""
    out: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            out.update(id(c) for c in ast.walk(node.value) if isinstance(c, ast.Constant))
    return out


def test_no_module_outside_the_protocol_layer_names_a_dbc_message_or_signal() -> None:
    messages, signals = _dbc_names()
    found = []
    for path in sorted((ROOT / "bench").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel.split("/")[1] in PROTOCOL_LAYER:
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        exported = _all_names(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.keyword) and node.arg in signals:  # dict(v, Position=...)
                found.append(f"{rel}:{node.value.lineno}: DBC signal '{node.arg}' as a keyword")
                continue
            if not (isinstance(node, ast.Constant) and isinstance(node.value, str)):
                continue
            name = node.value
            if id(node) in exported or (rel, name) in NOT_THE_DBC:
                continue
            if name in messages or name in signals:
                kind = "message" if name in messages else "signal"
                found.append(f"{rel}:{node.lineno}: DBC {kind} '{name}'")
    assert not found, (
        "these modules name the DBC instead of a binding role (bench/protocol/views.py):\n"
        + "\n".join(found)
    )


def _team_protocol(tmp_path: Path) -> Path:
    """The shipped DBC with every message and a dozen signals renamed, and its binding."""
    db = cantools.database.load_file(default_dbc_path())
    renamed_signals = {"Position": "ActPos", "Phase": "CrawlPhase", "EStopPressed": "EStopIn",
                       "SpeedPercent": "SpeedPct", "Forearm": "ForearmLen", "Fx": "ForceX",
                       "State": "St", "Command": "Cmd", "Min": "Lo", "Max": "Hi",
                       "NodeState": "NmtState", "Sequence": "Seq"}  # fmt: skip
    sig_of: dict[tuple[str, str], str] = {}
    for m in db.messages:
        old = m.name
        m.name = f"TEAM_{old.upper()}"
        for s in m.signals:
            new = renamed_signals.get(s.name, s.name)
            sig_of[(old, s.name)] = new
            s.name = new
    dbc = tmp_path / "team.dbc"
    dbc.write_text(db.as_dbc_string(), encoding="utf-8")
    binding = default_binding_path().read_text(encoding="utf-8")
    binding = binding.replace("dbc: ../trainer.dbc", f"dbc: {dbc}")

    def rename(match: re.Match[str]) -> str:
        msg, sig = match.group(1), match.group(2)
        return f": TEAM_{msg.upper()}.{sig_of[(msg, sig)]}"

    binding = re.sub(r": (\w+)\.(\w+)$", rename, binding, flags=re.M)
    path = tmp_path / "team.yaml"
    path.write_text(binding, encoding="utf-8")
    return path


def test_the_reference_runs_on_a_teams_own_dbc_and_sends_the_same_bytes(tmp_path: Path) -> None:
    """Every message renamed, signals of the drives, controller, safety node and HMI renamed:
    the reference controller, the nodes and the oracles follow the binding; on the bus the
    same frames (identifiers, payloads, counters and CRCs) as with the shipped DBC."""
    team = _team_protocol(tmp_path)
    assert "TEAM_CONTROLLER_STATE.CrawlPhase" in team.read_text(encoding="utf-8")
    [scenario] = load_scenario(SCENARIO)
    outs = {
        name: ScenarioRun(scenario, seed=1, report_dir=tmp_path / name, binding=b).run()
        for name, b in (("shipped", None), ("team", team))
    }
    shipped, ours = outs["shipped"].result, outs["team"].result
    assert shipped.passed, [c.message for c in shipped.checks if not c.passed]
    assert ours.passed, [c.message for c in ours.checks if not c.passed]

    def figures(checks: list) -> list[dict]:  # the messages name each DBC's messages
        return [{k: v for k, v in c.to_dict().items() if k != "message"} for c in checks]

    assert figures(ours.checks) == figures(shipped.checks)
    assert any("TEAM_" in c.message for c in ours.checks)
    logs = [outs[n].log_path for n in ("shipped", "team")]
    assert all(p is not None and p.is_file() for p in logs)
    a, b = (p.read_bytes() for p in logs)  # type: ignore[union-attr]
    assert a.count(b"\n") > 1000
    assert a == b


def test_a_view_sends_bound_fields_drops_unbound_roles_and_refuses_a_non_role() -> None:
    from bench.canbus.binding import load_binding
    from bench.protocol.views import MessageView, Views

    state = Views(load_binding()).out("controller", "state")
    assert state.signals({"phase": 0.5, "fault": 3}) == {"Phase": 0.5, "FaultCode": 3}
    only_phase = MessageView("TeamState", "controller", "state", (("CrawlPhase", "phase"),))
    assert only_phase.signals({"phase": 0.5, "fault": 3}) == {"CrawlPhase": 0.5}
    with pytest.raises(KeyError, match="no role controller.state.FaultCode"):
        state.signals({"FaultCode": 3})  # the DBC's name where a field belongs
