"""YAML files that remember where every value came from.

The device description, patient files, protocol bindings and scenarios are all YAML written by
people, so every error must point at ``file:line`` and the key. :func:`load_yaml` keeps a line
for every key path; :func:`validate` checks the data against a JSON Schema and turns the first
problem into an :class:`~bench.errors.InputError` that names the file, the line and the key and,
for a misspelt key, the nearest valid one.
"""

from __future__ import annotations

import difflib
import json
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml
from referencing import Registry, Resource

from bench import limits
from bench.errors import InputError

KeyPath = tuple[str | int, ...]

#: YAML 1.1 needs a dot in a float (``1e9`` is a string there); people write ``1e9`` for a number
_EXP_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")


class _TooMuch(yaml.YAMLError):
    """A document over one of :mod:`bench.limits`' bounds (raised while composing)."""

    def __init__(self, message: str, line: int | None) -> None:
        super().__init__(message)
        self.message, self.line = message, line


class BenchLoader(yaml.SafeLoader):
    """PyYAML's safe loader with the bench's bounds: nesting depth and aliases while composing,
    and ``1e9``-style floats read as numbers."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > limits.MAX_ALIASES:
                line = self.peek_event().start_mark.line + 1
                raise _TooMuch(f"more than {limits.MAX_ALIASES} YAML aliases (*name)", line)
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > limits.MAX_DEPTH:
                line = self.peek_event().start_mark.line + 1
                raise _TooMuch(f"nested deeper than {limits.MAX_DEPTH} levels", line)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


BenchLoader.add_implicit_resolver("tag:yaml.org,2002:float", _EXP_FLOAT, list("-+0123456789."))


def yaml_value(text: str) -> Any:
    """One value written on the command line (``-p speed=1e-1``), read as the files are."""
    loader: BenchLoader | None = None
    try:
        loader = BenchLoader(text)
        return loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        raise InputError(f"cannot read {text!r} as a value: {exc.problem or exc}") from None
    except yaml.YAMLError as exc:
        raise InputError(f"cannot read {text!r} as a value: {' '.join(str(exc).split())}") from None
    finally:
        if loader is not None:
            loader.dispose()


@dataclass
class Document:
    """Plain data loaded from YAML plus the 1-based line of every key path."""

    path: str
    data: Any
    lines: dict[KeyPath, int] = field(default_factory=dict)

    def line(self, key_path: Iterable[str | int]) -> int | None:
        """Line of ``key_path``, or of its nearest ancestor that has one."""
        kp = tuple(key_path)
        while kp:
            if kp in self.lines:
                return self.lines[kp]
            kp = kp[:-1]
        return self.lines.get((), None)

    def error(
        self, message: str, key_path: Iterable[str | int] = (), cls: type[InputError] = InputError
    ) -> InputError:
        kp = tuple(key_path)
        return cls(message, path=self.path, line=self.line(kp), key=dotted(kp) or None)


def dotted(key_path: Iterable[str | int]) -> str:
    """``("a", 0, "b")`` -> ``"a[0].b"``."""
    out = ""
    for k in key_path:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out


def load_yaml(path: str | Path, cls: type[InputError] = InputError) -> Document:
    """Load one YAML document, keeping line numbers; errors name the file and line."""
    p = Path(path)
    try:
        if p.is_dir():
            raise cls("is a directory, not a YAML file", path=str(p))
        size = p.stat().st_size
        if size > limits.MAX_FILE_BYTES:
            raise cls(
                f"file of {size} bytes is over the limit of {limits.MAX_FILE_BYTES} bytes",
                path=str(p),
            )
        raw = p.read_bytes()
    except FileNotFoundError:
        raise cls("file not found", path=str(p)) from None
    except OSError as exc:
        raise cls(f"cannot read file: {exc.strerror or exc}", path=str(p)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise cls(f"not UTF-8 text (byte 0x{raw[exc.start]:02x})", path=str(p), line=line) from None
    return parse_yaml(text, str(p), cls)


def parse_yaml(text: str, path: str, cls: type[InputError] = InputError) -> Document:
    if len(text) > limits.MAX_FILE_BYTES:
        raise cls(
            f"text of {len(text)} characters is over the limit of {limits.MAX_FILE_BYTES}", path
        )
    loader: BenchLoader | None = None
    try:
        loader = BenchLoader(text)
        node = loader.get_single_node()
        doc = Document(path, None)
        if node is not None:
            doc.data = _build(node, loader, (), doc.lines, path, cls, [0])
        return doc
    except _TooMuch as exc:
        raise cls(exc.message, path=path, line=exc.line) from None
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position or 0].count("\n") + 1
        what = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        raise cls(f"character {what} is not allowed in YAML", path=path, line=line) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = mark.line + 1 if mark is not None else None
        problem = exc.problem or exc.context or "malformed YAML"
        raise cls(f"malformed YAML: {problem}", path=path, line=where) from None
    except yaml.YAMLError as exc:
        raise cls(f"malformed YAML: {' '.join(str(exc).split())}", path=path) from None
    except (ValueError, OverflowError) as exc:  # a scalar a constructor cannot make (a date)
        raise cls(f"malformed YAML: {exc}", path=path) from None
    finally:
        if loader is not None:
            loader.dispose()


def _build(
    node: yaml.Node,
    loader: yaml.SafeLoader,
    kp: KeyPath,
    lines: dict[KeyPath, int],
    path: str,
    cls: type[InputError],
    count: list[int],
) -> Any:
    line = node.start_mark.line + 1
    count[0] += 1
    if count[0] > limits.MAX_NODES:
        raise cls(f"more than {limits.MAX_NODES} values (aliases expanded)", path, line)
    if len(kp) > limits.MAX_DEPTH:
        raise cls(f"nested deeper than {limits.MAX_DEPTH} levels (aliases expanded)", path, line)
    lines.setdefault(kp, line)
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        for knode, vnode in node.value:
            if knode.tag == "tag:yaml.org,2002:merge":
                raise cls("YAML merge keys (<<) are not supported", path, knode.start_mark.line + 1)
            key = loader.construct_object(knode, deep=True)
            if not isinstance(key, str):
                key = str(key)
            child = (*kp, key)
            if key in out:
                raise cls(f"duplicate key '{key}'", path, knode.start_mark.line + 1, dotted(child))
            lines[child] = knode.start_mark.line + 1
            out[key] = _build(vnode, loader, child, lines, path, cls, count)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [
            _build(v, loader, (*kp, i), lines, path, cls, count) for i, v in enumerate(node.value)
        ]
    return loader.construct_object(node, deep=True)


@cache
def load_schema(name: str) -> dict[str, Any]:
    """A JSON Schema shipped in ``bench/schemas``."""
    text = resources.files("bench.schemas").joinpath(name).read_text(encoding="utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema


@cache
def _registry() -> Registry:
    """Every shipped schema, addressable by its ``$id`` (``urn:crawl-bench:NAME``)."""
    resources_: list[tuple[str, Resource]] = []
    for entry in resources.files("bench.schemas").iterdir():
        if entry.name.endswith(".schema.json"):
            contents = json.loads(entry.read_text(encoding="utf-8"))
            resources_.append((contents["$id"], Resource.from_contents(contents)))
    return Registry().with_resources(resources_)


def validate(doc: Document, schema: dict[str, Any], cls: type[InputError] = InputError) -> None:
    """Raise ``cls`` for the first schema violation in file order."""
    validator = jsonschema.Draft202012Validator(schema, registry=_registry())
    errors = list(validator.iter_errors(doc.data))
    if not errors:
        return
    # A misspelt key is also a missing one: report the unknown key (it carries the suggestion)
    # before any missing-key error, then everything else in file order.
    rank = {"additionalProperties": 0, "required": 2}
    problems = sorted(
        ((rank.get(str(e.validator), 1), *_explain(doc, e)) for e in errors),
        key=lambda p: (p[0], p[1] is None, p[1] or 0),
    )
    _, line, key_path, message = problems[0]
    more = f" (and {len(problems) - 1} more problem(s))" if len(problems) > 1 else ""
    raise cls(message + more, path=doc.path, line=line, key=dotted(key_path) or None)


def _explain(doc: Document, err: jsonschema.ValidationError) -> tuple[int | None, KeyPath, str]:
    """Turn a jsonschema error into (line, key path, message) in the bench's words."""
    kp: KeyPath = tuple(err.absolute_path)
    inst = err.instance
    vv: Any = err.validator_value
    schema: dict[str, Any] = err.schema if isinstance(err.schema, dict) else {}
    if err.validator == "additionalProperties" and isinstance(inst, dict):
        allowed = set(schema.get("properties", {}))
        unknown = sorted(k for k in inst if k not in allowed)
        if unknown:
            key = unknown[0]
            hint = difflib.get_close_matches(key, sorted(allowed), n=1, cutoff=0.6)
            sugg = f"; did you mean '{hint[0]}'?" if hint else ""
            valid = ", ".join(sorted(allowed))
            msg = f"unknown key '{key}'{sugg} (valid keys here: {valid})"
            return doc.line((*kp, key)), (*kp, key), msg
    if err.validator == "required" and isinstance(inst, dict):
        missing = [k for k in vv if k not in inst]
        return doc.line(kp), kp, f"missing key '{missing[0]}'"
    if err.validator in ("exclusiveMinimum", "minimum", "exclusiveMaximum", "maximum"):
        bound = {
            "exclusiveMinimum": "must be > ",
            "minimum": "must be >= ",
            "exclusiveMaximum": "must be < ",
            "maximum": "must be <= ",
        }[str(err.validator)]
        return doc.line(kp), kp, f"value {inst!r} out of range: {bound}{vv}"
    if err.validator == "type":
        return doc.line(kp), kp, f"expected {vv}, got {inst!r}"
    if err.validator == "enum":
        options = ", ".join(repr(v) for v in vv)
        suggestion = ""
        if isinstance(inst, str):
            close = difflib.get_close_matches(inst, [str(v) for v in vv], n=1)
            suggestion = f"; did you mean '{close[0]}'?" if close else ""
        return doc.line(kp), kp, f"{inst!r} is not one of {options}{suggestion}"
    if err.validator in ("minItems", "maxItems"):
        return doc.line(kp), kp, f"expected {err.validator} {vv}, got {inst!r}"
    return doc.line(kp), kp, err.message
