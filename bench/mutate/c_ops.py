"""Mutation operators for C, on preprocessed sources parsed with tree-sitter-c.

As in comma.ai opendbc's safety mutation tests, every site is compiled in: a mutated
expression becomes ``((bench_mutation_active_id == N) ? (mutant) : (original))`` and a deleted
statement ``{ if (bench_mutation_active_id != N) { statement } }``, so one build holds every
mutant and the active one is picked per run (0: none). The operators are those of the Python
side that C has: constants, comparisons, ``&&``/``||``, negated conditions (``if``, ``while``,
``do``, ``for``, ``?:``), deleted call and assignment statements, swapped operands of ``-``,
``/``, ``%``, ``<<``, ``>>``, and ``fmin``/``fmax``.

Only code inside function bodies of the given source files is mutated (the preprocessor's line
markers say which file a line came from), and never where C needs a constant expression (a
``case`` label, an array size, an enumerator, a bit-field width, a ``static`` initializer).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.mutate.model import Mutant, Ranker, compact, stable_id

ACTIVE = "bench_mutation_active_id"
CMP_FLIPS = {
    "<": ("<=", ">"),
    "<=": ("<", ">="),
    ">": (">=", "<"),
    ">=": (">", "<="),
    "==": ("!=",),
    "!=": ("==",),
}
BOOL_FLIPS = {"&&": "||", "||": "&&"}
SWAP = frozenset({"-", "/", "%", "<<", ">>"})
MINMAX = {
    "fmin": "fmax",
    "fmax": "fmin",
    "fminf": "fmaxf",
    "fmaxf": "fminf",
    "fminl": "fmaxl",
    "fmaxl": "fminl",
}
#: subtrees where C needs a constant expression, or that are not code
_NO_MUTATION = frozenset(
    {
        "array_declarator",
        "enumerator",
        "bitfield_clause",
        "attribute_specifier",
        "attribute_declaration",
        "gnu_asm_expression",
        "static_assert_declaration",
        "preproc_call",
        "ms_declspec_modifier",
    }
)
_LINEMARKER = re.compile(rb'^#\s*(?:line\s+)?(\d+)\s+"((?:[^"\\]|\\.)*)"[^\n]*$', re.M)


def parser() -> Any:
    """A tree-sitter parser for C (tree-sitter and tree-sitter-c are needed here only)."""
    import tree_sitter
    import tree_sitter_c

    return tree_sitter.Parser(tree_sitter.Language(tree_sitter_c.language()))


@dataclass
class LineMap:
    """Preprocessed row (0-based) -> (original file, 1-based line), from the line markers."""

    rows: list[tuple[str, int]]

    @classmethod
    def of(cls, text: bytes) -> tuple[LineMap, bytes]:
        """The map and the text with every marker line blanked (same offsets, parseable)."""
        rows: list[tuple[str, int]] = []
        file, line = "", 1
        blanked = bytearray(text)
        start = 0
        for raw in text.split(b"\n"):
            m = _LINEMARKER.match(raw)
            if m:
                line = int(m.group(1))
                file = m.group(2).decode("utf-8", "replace").replace("\\\\", "\\")
                blanked[start : start + len(raw)] = b" " * len(raw)
                rows.append((file, 0))
            else:
                rows.append((file, line))
                line += 1
            start += len(raw) + 1
        return cls(rows), bytes(blanked)

    def at(self, row: int) -> tuple[str, int]:
        return self.rows[row] if row < len(self.rows) else ("", 0)


@dataclass
class Site:
    """One mutation point: the mutant record and how to write it into the build."""

    mutant: Mutant
    node: Any
    kind: str  # "expr" (a ternary on the node) or "stmt" (a guarded statement)
    #: (emit, the node's own text) -> the mutated text (kind "expr")
    build: Callable[[Callable[[Any], str], str], str]


def _number(text: str) -> tuple[float | int, str, str] | None:
    """``"0x1Fu"`` -> (31, "0x", "u"); None for what is not a plain number."""
    t = text.replace("'", "")  # C23 digit separators
    m = re.fullmatch(r"(0[xX][0-9a-fA-F]+|[0-9]+)([uUlL]*)", t)
    if m:
        body, suffix = m.groups()
        if body.startswith(("0x", "0X")):
            return int(body, 16), "0x", suffix
        if len(body) > 1 and body.startswith("0"):
            return int(body, 8), "0", suffix
        return int(body), "", suffix
    m = re.fullmatch(r"((?:[0-9]+\.[0-9]*|\.[0-9]+|[0-9]+)(?:[eE][+-]?[0-9]+)?)([fFlL]?)", t)
    if m and any(c in m.group(1) for c in ".eE"):
        return float(m.group(1)), "float", m.group(2)
    return None


def _literal(value: float | int, kind: str, suffix: str) -> str:
    if kind == "float":
        text = repr(float(value))
        if "e" not in text and "." not in text and "inf" not in text:
            text += ".0"
    else:
        text = str(int(value))
        if int(value) < 0 and "u" in suffix.lower():
            return ""  # an unsigned literal cannot go negative
    text += suffix
    return f"({text})" if value < 0 else text


def _const_variants(value: float | int, kind: str) -> list[tuple[str, float | int]]:
    if kind == "float":
        cands = [
            ("x0.5", value * 0.5),
            ("x2", value * 2.0),
            ("+1", value + 1.0),
            ("-1", value - 1.0),
        ]
    else:
        v = int(value)
        cands = [("x0.5", v // 2), ("x2", v * 2), ("+1", v + 1), ("-1", v - 1)]
    out, seen = [], {value}
    for label, new in cands:
        if new not in seen:
            seen.add(new)
            out.append((label, new))
    return out


Build = Callable[[Callable[[Any], str], str], str]


def _const(text: str) -> Build:
    return lambda emit, own: text


def _call(name: str, args: Any) -> Build:
    return lambda emit, own: name + emit(args)


def _function_name(fn: Any) -> str:
    d = fn.child_by_field_name("declarator")
    while d is not None and d.type != "identifier":
        d = d.child_by_field_name("declarator")
    return d.text.decode("utf-8") if d is not None else "<function>"


def _has_error(node: Any) -> bool:
    return bool(node.has_error)


@dataclass
class _Walk:
    text: bytes
    lines: LineMap
    keep: Callable[[str], str | None]  # original file -> its display name, None: not mutated
    operators: frozenset[str] | None
    sites: list[Site] = field(default_factory=list)
    rankers: dict[tuple[str, str], Ranker] = field(default_factory=dict)

    def src(self, node: Any) -> str:
        return self.text[node.start_byte : node.end_byte].decode("utf-8", "replace")

    def gap(self, a: Any, b: Any) -> str:
        return self.text[a.end_byte : b.start_byte].decode("utf-8", "replace")

    def add(
        self,
        op: str,
        variant: str,
        node: Any,
        scope: str,
        shown: tuple[str, str],
        build: Callable[[Callable[[Any], str], str], str],
        kind: str = "expr",
    ) -> None:
        if self.operators is not None and op not in self.operators:
            return
        file, line = self.lines.at(node.start_point[0])
        name = self.keep(file)
        if name is None:
            return
        _, end_line = self.lines.at(node.end_point[0])
        context = compact(self.src(node))
        rank = self.rankers.setdefault((name, scope), Ranker()).rank(op, variant, context)
        ident = stable_id(name, scope, op, f"{op}|{variant}|{context}|{rank}")
        m = Mutant(
            ident,
            name,
            scope,
            op,
            line,
            node.start_point[1],
            end_line or line,
            node.end_point[1],
            compact(shown[0]),
            compact(shown[1]),
            (line, end_line or line),
        )
        self.sites.append(Site(m, node, kind, build))

    def run(self, root: Any) -> None:
        for fn in _functions(root):
            if _has_error(fn):
                continue  # a construct tree-sitter could not parse: leave the function alone
            body = fn.child_by_field_name("body")
            if body is not None:
                self.visit(body, _function_name(fn))

    def visit(self, node: Any, scope: str) -> None:
        t = node.type
        if t in _NO_MUTATION:
            return
        if t == "declaration" and any(
            c.type == "storage_class_specifier" and c.text in (b"static", b"extern")
            for c in node.children
        ):
            return
        if t == "case_statement":
            value = node.child_by_field_name("value")
            for c in node.children:
                if value is None or c.id != value.id:
                    self.visit(c, scope)
            return
        self.sites_of(node, scope)
        for c in node.children:
            self.visit(c, scope)

    def sites_of(self, node: Any, scope: str) -> None:
        t = node.type
        if t == "number_literal":
            parsed = _number(self.src(node))
            if parsed is not None:
                value, kind, suffix = parsed
                for label, new in _const_variants(value, kind):
                    lit = _literal(new, kind, suffix)
                    if lit:
                        self.add("const", label, node, scope, (self.src(node), lit), _const(lit))
        elif t in ("true", "false"):
            flip = "false" if t == "true" else "true"
            self.add("const", "not", node, scope, (t, flip), _const(flip))
        elif t == "binary_expression":
            self.binary(node, scope)
        elif t in ("if_statement", "while_statement", "do_statement"):
            cond = node.child_by_field_name("condition")
            if cond is not None:
                self.negate(cond, scope, parenthesized=cond.type == "parenthesized_expression")
        elif t in ("for_statement", "conditional_expression"):
            cond = node.child_by_field_name("condition")
            if cond is not None:
                self.negate(cond, scope, parenthesized=False)
        elif t == "expression_statement":
            self.statement(node, scope)
        elif t == "call_expression":
            fn = node.child_by_field_name("function")
            args = node.child_by_field_name("arguments")
            if fn is not None and args is not None and fn.type == "identifier":
                other = MINMAX.get(self.src(fn))
                if other is not None:
                    self.add(
                        "minmax",
                        "",
                        node,
                        scope,
                        (self.src(node), other + self.src(args)),
                        _call(other, args),
                    )

    def binary(self, node: Any, scope: str) -> None:
        left = node.child_by_field_name("left")
        right = node.child_by_field_name("right")
        op = node.child_by_field_name("operator")
        if left is None or right is None or op is None:
            return
        sym = op.type
        before = self.text[left.end_byte : op.start_byte].decode("utf-8", "replace")
        after = self.text[op.end_byte : right.start_byte].decode("utf-8", "replace")
        ls, rs = self.src(left), self.src(right)

        def replaced(new: str) -> Callable[[Callable[[Any], str], str], str]:
            return lambda emit, own: emit(left) + before + new + after + emit(right)

        if sym in CMP_FLIPS:
            for new in CMP_FLIPS[sym]:
                self.add(
                    "cmp",
                    f"{sym}>{new}",
                    node,
                    scope,
                    (self.src(node), f"{ls}{before}{new}{after}{rs}"),
                    replaced(new),
                )
        elif sym in BOOL_FLIPS:
            new = BOOL_FLIPS[sym]
            self.add(
                "bool",
                f"{sym}>{new}",
                node,
                scope,
                (self.src(node), f"{ls}{before}{new}{after}{rs}"),
                replaced(new),
            )
        elif sym in SWAP and compact(ls) != compact(rs):
            self.add(
                "swap",
                sym,
                node,
                scope,
                (self.src(node), f"({rs}) {sym} ({ls})"),
                lambda emit, own: f"({emit(right)}) {sym} ({emit(left)})",
            )

    def negate(self, cond: Any, scope: str, parenthesized: bool) -> None:
        text = self.src(cond)
        if parenthesized:
            self.add("neg", "", cond, scope, (text, f"(!{text})"), lambda emit, own: f"(!{own})")
        else:
            self.add("neg", "", cond, scope, (text, f"!({text})"), lambda emit, own: f"!({own})")

    def statement(self, node: Any, scope: str) -> None:
        parent = node.parent
        if parent is None or parent.type not in (
            "compound_statement",
            "case_statement",
            "labeled_statement",
        ):
            return
        expr = next((c for c in node.named_children), None)
        if expr is None or expr.type not in (
            "call_expression",
            "assignment_expression",
            "update_expression",
        ):
            return
        self.add("del", "", node, scope, (self.src(node), ";"), lambda emit, own: "", kind="stmt")


def _functions(root: Any) -> Iterator[Any]:
    stack = [root]
    while stack:
        n = stack.pop()
        if n.type == "function_definition":
            yield n
            continue
        stack.extend(reversed(n.children))


def find_sites(
    preprocessed: bytes,
    keep: Callable[[str], str | None],
    operators: frozenset[str] | None = None,
) -> tuple[list[Site], Any]:
    """The mutation sites of one preprocessed translation unit, in source order, and its tree.

    ``keep(file)`` gives the display name of a file named by a line marker, or None for code
    that is not mutated (system headers, the bench's own header).
    """
    lines, blanked = LineMap.of(preprocessed)
    tree = parser().parse(blanked)
    walk = _Walk(blanked, lines, keep, operators)
    walk.run(tree.root_node)
    return walk.sites, tree


def instrument(preprocessed: bytes, sites: list[Site], tree: Any, first_index: int) -> str:
    """The translation unit with every site switchable; sites are numbered from
    ``first_index`` in their order (the numbers are the ``mutant.index`` the caller keeps)."""
    at_node: dict[int, list[tuple[int, Site]]] = {}
    inside: set[int] = set()
    for k, site in enumerate(sites):
        at_node.setdefault(site.node.id, []).append((first_index + k, site))
        n = site.node
        while n is not None:
            inside.add(n.id)
            n = n.parent
    text = preprocessed  # same offsets as the blanked text the tree was parsed from
    memo: dict[int, str] = {}

    def raw(a: int, b: int) -> str:
        return text[a:b].decode("utf-8", "replace")

    def emit(node: Any) -> str:
        if node.id in memo:
            return memo[node.id]
        if node.id not in inside:
            out = raw(node.start_byte, node.end_byte)
        else:
            parts, at = [], node.start_byte
            for c in node.children:
                parts += [raw(at, c.start_byte), emit(c)]
                at = c.end_byte
            parts.append(raw(at, node.end_byte))
            out = own = "".join(parts)
            for n, site in at_node.get(node.id, ()):
                if site.kind == "stmt":
                    out = f"{{ if ({ACTIVE} != {n}) {{ {out} }} }}"
                else:
                    mutated = site.build(emit, own)
                    out = f"(({ACTIVE} == {n}) ? ({mutated}) : ({out}))"
                    if site.node.type == "parenthesized_expression":
                        out = f"({out})"  # the if/while still needs its parentheses
        memo[node.id] = out
        return out

    return emit(tree.root_node)


def runtime(count: int, env: str) -> str:
    """The active-id variable and its setters, for the first translation unit."""
    return (
        f"int {ACTIVE} = 0;\n"
        "extern char *getenv(const char *);\n"
        "__attribute__((constructor)) static void bench_mutation_init(void) {\n"
        f'    const char *s = getenv("{env}");\n'
        "    int v = 0;\n"
        "    for (; s != 0 && *s >= '0' && *s <= '9'; ++s) v = v * 10 + (*s - '0');\n"
        f"    {ACTIVE} = v;\n"
        "}\n"
        f"void bench_mutation_set_active(int id) {{ {ACTIVE} = id; }}\n"
        f"int bench_mutation_count(void) {{ return {count}; }}\n"
    )


def extern_decl() -> str:
    return f"extern int {ACTIVE};\n"


def display_names(sources: list[Path]) -> dict[str, str]:
    """Resolved path -> the name a source goes by in ids (its file name)."""
    return {str(p.resolve()): p.name for p in sources}
