"""Parameters and parametrisation: ``${name}`` substitution and the cartesian product.

``params`` gives fixed values and ``parametrize`` lists of values; a scenario file becomes one
variant per combination of the ``parametrize`` lists (in the order the file lists them), with
an id like ``patient=male_p95-speed=0.5``. Anywhere outside those two sections a value that is
exactly ``"${name}"`` becomes the parameter's value with its type; ``${name}`` inside a longer
string is replaced by its text. Every substituted value remembers where it came from, so an
error in it can point at the line that gave the value rather than the line that used it.
"""

from __future__ import annotations

import copy
import difflib
import itertools
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from bench import limits
from bench.scenario.errors import ScenarioParamError
from bench.yamlio import Document, KeyPath, dotted

REF = re.compile(r"\$\{([^}]*)\}")
NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
PARAM_SECTIONS = ("params", "parametrize")


@dataclass(frozen=True)
class Variant:
    """One combination: its id, parameter values, the substituted data and value sources.

    ``sources`` maps each key path that received a substituted value to the key path of the
    value's definition (``("parametrize", "speed", 1)`` or ``("params", "speed")``).
    """

    id: str
    values: Mapping[str, Any]
    data: Any
    sources: Mapping[KeyPath, KeyPath] = field(default_factory=dict)


def references(data: Any, kp: KeyPath = ()) -> Iterator[tuple[KeyPath, str]]:
    """Every ``${name}`` use outside params/parametrize: (key path, name)."""
    if isinstance(data, dict):
        for k, v in data.items():
            if kp == () and k in PARAM_SECTIONS:
                continue
            yield from references(v, (*kp, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from references(v, (*kp, i))
    elif isinstance(data, str):
        for m in REF.finditer(data):
            yield kp, m.group(1)


def check_references(doc: Document) -> None:
    """Every ``${name}`` must name a defined parameter; parameters may not use parameters."""
    data = doc.data
    params: dict[str, Any] = data.get("params") or {}
    grid: dict[str, list[Any]] = data.get("parametrize") or {}
    for name in params:
        if name in grid:
            raise doc.error(
                f"parameter '{name}' is in both params and parametrize",
                ("parametrize", name),
                ScenarioParamError,
            )
    for section in PARAM_SECTIONS:
        for kp, name in references(data.get(section) or {}, (section,)):
            msg = f"parameters cannot use parameters ('${{{name}}}')"
            raise doc.error(msg, kp, ScenarioParamError)
    defined = sorted({*params, *grid})
    for kp, name in references(data):
        if not NAME.match(name):
            raise doc.error(f"bad parameter reference '${{{name}}}'", kp, ScenarioParamError)
        if name not in params and name not in grid:
            hint = difflib.get_close_matches(name, defined, n=1, cutoff=0.6)
            sugg = f"; did you mean '{hint[0]}'?" if hint else ""
            where = f" (defined: {', '.join(defined)})" if defined else " (no params defined)"
            raise doc.error(
                f"undefined parameter '${{{name}}}'{sugg}{where}", kp, ScenarioParamError
            )


def combination_id(values: Mapping[str, Any]) -> str:
    return "-".join(f"{k}={_text(v)}" for k, v in values.items())


def expand(doc: Document, overrides: Mapping[str, Any] | None = None) -> list[Variant]:
    """One :class:`Variant` per combination of ``parametrize``; ``doc`` must pass
    :func:`check_references` first.

    ``overrides`` (e.g. from the command line) replace a ``params`` value or pin a
    ``parametrize`` axis to one value; naming an unknown parameter is an error.
    """
    data = doc.data
    params: dict[str, Any] = dict(data.get("params") or {})
    grid: dict[str, list[Any]] = {k: list(v) for k, v in (data.get("parametrize") or {}).items()}
    param_src: dict[str, KeyPath] = {k: ("params", k) for k in params}
    pinned: dict[str, Any] = {}
    for name, value in (overrides or {}).items():
        if name in params:
            params[name] = value
            param_src[name] = ()
        elif name in grid:
            pinned[name] = value
        else:
            defined = ", ".join(sorted({*params, *grid})) or "none"
            raise ScenarioParamError(
                f"override of unknown parameter '{name}' (defined: {defined})", path=doc.path
            )
    axes = list(grid)
    choices: list[list[tuple[int | None, Any]]] = []
    for name in axes:
        if name in pinned:
            choices.append([(None, pinned[name])])
        else:
            choices.append(list(enumerate(grid[name])))
    count = 1
    for c in choices:
        count *= len(c)
    if count > limits.MAX_COMBINATIONS:
        sizes = " x ".join(str(len(c)) for c in choices)
        raise doc.error(
            f"{sizes} = {count} combinations, over the limit of {limits.MAX_COMBINATIONS} per "
            "file (split the file, or pin an axis with -p NAME=VALUE)",
            ("parametrize",),
            ScenarioParamError,
        )
    variants: list[Variant] = []
    for combo in itertools.product(*choices):
        values = dict(params)
        src = dict(param_src)
        grid_values: dict[str, Any] = {}
        for name, (i, value) in zip(axes, combo, strict=True):
            values[name] = value
            grid_values[name] = value
            src[name] = ("parametrize", name, i) if i is not None else ()
        body = {k: v for k, v in data.items() if k not in PARAM_SECTIONS}
        sources: dict[KeyPath, KeyPath] = {}
        out = _substitute(copy.deepcopy(body), (), values, src, sources)
        for k in PARAM_SECTIONS:
            if k in data:
                out[k] = data[k]
        variants.append(Variant(combination_id(grid_values), values, out, sources))
    return variants


def _substitute(
    node: Any,
    kp: KeyPath,
    values: Mapping[str, Any],
    src: Mapping[str, KeyPath],
    sources: dict[KeyPath, KeyPath],
) -> Any:
    if isinstance(node, dict):
        return {k: _substitute(v, (*kp, k), values, src, sources) for k, v in node.items()}
    if isinstance(node, list):
        return [_substitute(v, (*kp, i), values, src, sources) for i, v in enumerate(node)]
    if isinstance(node, str):
        whole = REF.fullmatch(node)
        if whole:
            name = whole.group(1)
            if src[name]:
                sources[kp] = src[name]
            return copy.deepcopy(values[name])
        if REF.search(node):
            names = [m.group(1) for m in REF.finditer(node)]
            for name in names:
                if src[name]:
                    sources.setdefault(kp, src[name])
            return REF.sub(lambda m: _text(values[m.group(1)]), node)
    return node


def source_of(variant: Variant, key: str | None) -> KeyPath | None:
    """The definition of the substituted value at or above the dotted ``key``, if any."""
    if not key:
        return None
    for use, origin in variant.sources.items():
        d = dotted(use)
        if key == d or key.startswith(d + ".") or key.startswith(d + "["):
            return origin
    return None


def _text(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and v.is_integer():
        return repr(v)
    return str(v)
