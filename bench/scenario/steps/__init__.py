"""Step kinds of a scenario: one module each, registered by name.

A step kind is one file: its typed step (a frozen dataclass), its JSON-Schema fragment, how the
loader builds it from YAML (``parse``) and what the runner does with it (``run``). The loader and
the runner look kinds up in :data:`STEP_KINDS`; ``bench/schemas/scenario.schema.json`` is
generated from the fragments (``python -m bench.scenario.schema``). Adding a step kind is a new
module here (found by name) and its test; then regenerate the schema.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from bench.device.model import Device
    from bench.scenario.errors import ScenarioSemanticError
    from bench.scenario.model import Step
    from bench.scenario.runner import ScenarioRun
    from bench.yamlio import KeyPath


class ParseContext(Protocol):
    """What a step or check kind's ``parse`` may ask of the loader (the loader implements it)."""

    device: Device
    binding: Any  # the scenario's protocol binding (None where it cannot be read)

    def err(self, msg: str, *kp: str | int) -> ScenarioSemanticError: ...


Parse = Callable[[ParseContext, int, "int | None", dict[str, Any], "KeyPath"], "Step"]
Run = Callable[["ScenarioRun", Any], None]


@dataclass(frozen=True)
class StepKind:
    """One step kind: the YAML key, its schema fragment, its parse and its run."""

    name: str
    schema: Mapping[str, Any]
    parse: Parse
    run: Run
    #: other schema definitions the fragment refers to (``#/$defs/NAME``)
    defs: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    #: whether the step waits (for the scenario's time budget): seconds it may block
    blocks_s: Callable[[Any], float] = field(default=lambda step: 0.0)


STEP_KINDS: dict[str, StepKind] = {}


def modules() -> list[str]:
    """Every step module of this package (each registers its kind when imported)."""
    import pkgutil

    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


#: the schema of a step's ``verifies`` (the requirement ids its own check verifies)
VERIFIES = {
    "type": "array",
    "items": {"type": "string", "pattern": "^REQ-[A-Z]+-[0-9]{3}$"},
    "uniqueItems": True,
    "description": "requirement ids this step's check verifies (assets/requirements.yaml)",
}


def verifies(ctx: ParseContext, body: dict[str, Any], kp: KeyPath) -> tuple[str, ...]:
    """The ``verifies`` ids of a step body, each a known requirement (else an error)."""
    from bench.requirements import RequirementsError, shipped

    ids = tuple(str(x) for x in body.pop("verifies", ()) or ())
    for j, rid in enumerate(ids):
        try:
            shipped()[rid]
        except RequirementsError as exc:
            raise ctx.err(exc.detail, *kp, "verifies", j) from None
    return ids


def register(kind: StepKind) -> StepKind:
    old = STEP_KINDS.get(kind.name)
    # a module imported again (a test's fresh sys.modules) registers its kind again
    if old is not None and old.run.__module__ != kind.run.__module__:
        raise ValueError(f"step kind '{kind.name}' is registered twice")
    STEP_KINDS[kind.name] = kind
    return kind


def load_all() -> dict[str, StepKind]:
    """Every step kind (importing the modules registers them)."""
    for m in modules():
        importlib.import_module(f"{__name__}.{m}")
    return STEP_KINDS


def kind_of(name: str) -> StepKind:
    load_all()
    return STEP_KINDS[name]
