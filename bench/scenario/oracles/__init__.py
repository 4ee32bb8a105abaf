"""Whole-run checks: one module per oracle family, each check kind registered by name.

An oracle is ``(record, check) -> CheckResult`` (or a list of them, e.g. one per side): it
reads a :class:`~bench.scenario.record.RunRecord` and the check's SI parameters and answers in
report units (deg, mm, ms, s, %, steps) with a message a firmware engineer can act on. Its
limits come from ``assets/requirements.yaml`` (a scenario may tighten them, never loosen them),
never from the firmware under test, and every result names the requirement ids it verifies.

Families: :mod:`.kinematic` (IK/FK consistency, tracking of the predicted motion, the paper's
jtraj), :mod:`.timing` (period, phase, cycle count, start), :mod:`.limits` (range of motion,
speeds, setpoints), :mod:`.tail` (lateral bend), :mod:`.safety` (reactions, disabled drives),
:mod:`.bus` (conformance of the firmware's frames, E2E, cycle times, bus load, replies),
:mod:`.state` (final state, the state machine, sessions), :mod:`.active` (the admittance
model), :mod:`.setup` (setup tolerances). A check kind is one function in its family plus its
:class:`CheckKind` entry (a new family is a new module here, found by name);
``bench/schemas/scenario.schema.json`` is generated from the entries.

Conformance checks (``implicit``) judge every run unless the scenario opts out by name
(``skip_conformance: [NAME]``).
"""

from __future__ import annotations

import importlib
import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from bench.report.results import CheckResult
from bench.scenario.model import Check, Scenario
from bench.scenario.oracles.common import fail, tighten_only

if TYPE_CHECKING:
    from bench.scenario.record import RunRecord
    from bench.scenario.steps import ParseContext
    from bench.yamlio import KeyPath

log = logging.getLogger(__name__)

Judge = Callable[["RunRecord", Check], "CheckResult | list[CheckResult]"]
ParseCheck = Callable[["ParseContext", dict[str, Any], dict[str, Any], "KeyPath"], None]


def _no_parse(ctx: Any, body: dict[str, Any], params: dict[str, Any], kp: Any) -> None:
    return None


@dataclass(frozen=True)
class CheckKind:
    """One check kind: its YAML name, schema fragment, judge and the requirements it verifies."""

    name: str
    schema: Mapping[str, Any]
    judge: Judge
    #: the requirement ids a check of this kind verifies, from its (SI) parameters
    requirements: Callable[[Mapping[str, Any]], tuple[str, ...]]
    #: semantic checks and defaults, filling ``params`` in place (the loader's last phase)
    parse: ParseCheck = _no_parse
    #: the check's name from its parameters (made unique by the loader)
    base_name: Callable[[Mapping[str, Any]], str] | None = None
    #: judged on every run where ``applies`` holds, unless the scenario opts out by name
    implicit: bool = False
    applies: Callable[[Any], bool] = field(default=lambda s: True)
    #: an implicit kind judged once per parameter set its steps call for (e.g. a reaction per
    #: injected event), each unless the scenario has a check of this kind with those parameters
    implicit_params: Callable[[Any], list[dict[str, Any]]] | None = None
    #: a check of the bench itself (it verifies no requirement of the firmware)
    of_bench: bool = False
    #: which patient its results compare against: "entered" (the chain told to the firmware),
    #: "true" (the patient in the plant) or "" (none); each result carries it into the report
    basis: str = ""

    def name_of(self, params: Mapping[str, Any]) -> str:
        return self.base_name(params) if self.base_name else self.name

    @classmethod
    def limited(
        cls,
        name: str,
        schema: Mapping[str, Any],
        judge: Judge,
        rid: str,
        *keys: str,
        also: tuple[str, ...] = (),
        **kw: Any,
    ) -> CheckKind:
        """A kind verifying requirement ``rid`` (and ``also``), whose parameters ``keys`` may
        tighten ``rid``'s limit in a scenario but never loosen it."""
        rids = (rid, *also)
        return cls(name, schema, judge, lambda p: rids, tighten_only(rid, *keys), **kw)


CHECK_KINDS: dict[str, CheckKind] = {}
#: modules of this package that hold no check kinds
HELPERS = ("common",)


def modules() -> list[str]:
    """Every family module of this package (each registers its kinds when imported)."""
    import pkgutil

    return sorted(m.name for m in pkgutil.iter_modules(__path__)
                  if not m.name.startswith("_") and m.name not in HELPERS)  # fmt: skip


def register(*kinds: CheckKind) -> None:
    for k in kinds:
        old = CHECK_KINDS.get(k.name)
        # a module imported again (a test's fresh sys.modules) registers its kinds again
        if old is not None and old.judge.__module__ != k.judge.__module__:
            raise ValueError(f"check kind '{k.name}' is registered twice")
        CHECK_KINDS[k.name] = k


def load_all() -> dict[str, CheckKind]:
    for m in modules():
        importlib.import_module(f"{__name__}.{m}")
    return CHECK_KINDS


def judge_check(record: RunRecord, check: Check) -> list[CheckResult]:
    """One check's results; an oracle that raises gives a failed result naming the error."""
    kind = load_all().get(check.kind)
    if kind is None:
        return [fail(check, f"no oracle for check kind '{check.kind}'")]
    try:
        out = kind.judge(record, check)
    except Exception as exc:  # a broken oracle must not hide the other checks
        log.exception("oracle %s failed", check.name)
        return [fail(check, f"{check.kind}: the oracle failed: {type(exc).__name__}: {exc}")]
    got = out if isinstance(out, list) else [out]
    if kind.basis:
        got = [r if r.basis else replace(r, basis=kind.basis) for r in got]
    return got


def judge(record: RunRecord, scenario: Scenario) -> list[CheckResult]:
    """Every check of ``scenario`` (its own, then the implicit ones), in order."""
    out: list[CheckResult] = []
    for c in scenario.checks:
        got = judge_check(record, c)
        if c.implicit:  # a conformance check with nothing to judge in this run says nothing
            got = [r for r in got if r.judged]
        out.extend(got)
    return out


__all__ = ["CHECK_KINDS", "CheckKind", "judge", "judge_check", "load_all", "register"]
