"""What the oracle families share: results, sides, the worst sample, limits from requirements."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from bench.protocol import Command, State
from bench.report.results import CheckResult
from bench.requirements import requirement
from bench.scenario.model import Check
from bench.scenario.record import SIDES, BoolArray, FloatArray, IntArray, RunRecord

if TYPE_CHECKING:
    from bench.scenario.steps import ParseContext
    from bench.yamlio import KeyPath

JOINTS = ("shoulder", "elbow", "wrist")
DEG = 180.0 / math.pi
MOVING_STATES = (State.SETUP, State.RUNNING, State.STOPPING)


def result(
    check: Check,
    value: float | None,
    limit: float | None,
    unit: str,
    passed: bool,
    message: str,
    *,
    t_s: float | None = None,
    name: str | None = None,
    requirements: tuple[str, ...] | None = None,
) -> CheckResult:
    """A check's result in report units; non-finite numbers become None."""
    v = None if value is None or not math.isfinite(value) else float(value)
    lim = None if limit is None or not math.isfinite(limit) else float(limit)
    t = None if t_s is None or not math.isfinite(t_s) else float(t_s)
    reqs = check.requirements if requirements is None else requirements
    return CheckResult(
        name or check.name,
        v,
        lim,
        unit,
        bool(passed),
        message,
        check.line,
        requirements=reqs,
        t_s=t,
    )


def fail(check: Check, message: str, unit: str = "", **kw: Any) -> CheckResult:
    """A failed check with nothing to measure (``message`` says what is missing)."""
    return result(check, None, None, unit, False, message, **kw)


def not_judged(check: Check, message: str, unit: str = "", name: str | None = None) -> CheckResult:
    """A check that had nothing to judge: never a pass. An implicit check's is left out."""
    from dataclasses import replace

    return replace(fail(check, f"not judged: {message}", unit, name=name), judged=False)


def sides_of(check: Check, record: RunRecord) -> list[str]:
    side = check.get("side", "both")
    names = [s for s in SIDES if s in record.sides] if side == "both" else [side]
    return [s for s in names if s in record.sides]


def wrap(a: Any) -> Any:
    """Angles to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a), 2.0 * np.pi)


def worst(err: FloatArray, record: RunRecord) -> tuple[float, str, float, int] | None:
    """(value, joint name, time, sample index) of the largest entry of (N, 3) ``err``."""
    if err.size == 0 or not np.isfinite(err).any():
        return None
    flat = int(np.nanargmax(err))
    i, j = divmod(flat, err.shape[1])
    return float(err[i, j]), JOINTS[j] if err.shape[1] == 3 else "", float(record.t_s[i]), i


def notes(parts: Iterable[str]) -> str:
    text = "; ".join(n for n in parts if n)
    return f"; {text}" if text else ""


def states_at(record: RunRecord, t: FloatArray) -> IntArray:
    """The controller state in force at each of ``t`` (the last Controller_State; -1 before)."""
    tl = record.timeline
    if not len(tl):
        return np.full(len(t), -1, dtype=np.int64)
    idx = np.searchsorted(tl.t_s, t, side="right") - 1
    return np.asarray(np.where(idx >= 0, tl.state[np.clip(idx, 0, None)], -1), dtype=np.int64)


def states_at_samples(record: RunRecord) -> IntArray:
    """The controller state in force at each sample (the last Controller_State; -1 before)."""
    return states_at(record, record.t_s)


def in_windows(t: FloatArray, windows: list[tuple[float, float]]) -> BoolArray:
    """Whether each of ``t`` lies in one of ``windows`` ([start, end], ends included)."""
    out = np.zeros(len(t), dtype=bool)
    for a, b in windows:
        out |= (t >= a) & (t <= b)
    return out


def command_name(code: int) -> str:
    """A session command's name ("reset"), or its number when the DBC has none."""
    return Command(code).name.lower() if code in Command._value2member_map_ else str(code)


def state_name(v: int) -> str:
    return State(v).name.lower() if v in State._value2member_map_ else f"unknown state {v}"


def limit(check: Check, key: str, rid: str) -> float:
    """The check's limit ``key`` (SI) when the scenario gave one, else the requirement's."""
    v = check.params.get(key)
    return float(v) if v is not None else requirement(rid).limit_si


def no_looser(
    ctx: ParseContext,
    body: Mapping[str, Any],
    params: Mapping[str, Any],
    key_si: str,
    rid: str,
    kp: KeyPath,
    *,
    lower_bound: bool = False,
) -> None:
    """A scenario may tighten a requirement's limit, never loosen it: refuse a looser one."""
    if key_si not in params or params[key_si] is None:
        return
    req = requirement(rid)
    value, bound = float(params[key_si]), req.limit_si
    looser = value < bound - 1e-12 if lower_bound else value > bound + 1e-12
    if looser:
        yaml_key = next((k for k in body if k.startswith(key_si.rsplit("_", 1)[0])), key_si)
        raise ctx.err(
            f"{body.get(yaml_key)} is looser than {rid}'s limit {req.limit:g} {req.unit} "
            f"({req.title}); a scenario may only tighten it",
            *kp,
            yaml_key,
        )


def obj(desc: str, **props: Any) -> dict[str, Any]:
    """A check kind's schema fragment: an object with these properties and no others."""
    return {"type": "object", "additionalProperties": False, "description": desc,
            "properties": props}  # fmt: skip


#: schema of a limit a scenario may give (a positive number)
POSITIVE = {"type": "number", "exclusiveMinimum": 0}
#: ... or zero (a tolerance)
NON_NEGATIVE = {"type": "number", "minimum": 0}


def tighten_only(rid: str, *keys: str) -> Any:
    """A check kind's parse: each of ``keys`` may tighten requirement ``rid``, never loosen it."""

    def parse(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
        for key in keys:
            no_looser(ctx, body, params, key, rid, kp)

    return parse
