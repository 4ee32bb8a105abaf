"""Mutation operators for Python sources, on the ``ast`` with the source text spliced.

:func:`python_mutants` finds every site of one file and returns one :class:`Mutant` per change;
:func:`apply` makes the mutated source. A mutant replaces one span of the file with new text and
keeps the file's line count, so a traceback from a mutant points at the line it came from.

Not mutated: docstrings, ``assert`` statements, type annotations, decorators, ``__all__``,
``if TYPE_CHECKING:`` blocks, ``raise`` statements, logging calls (``log.info(...)``,
``warnings.warn``, ``print``), and the code that only formats messages (f-strings,
``"..." % x``, ``.format()``, ``__repr__``/``__str__``, and a call statement whose every
argument is such a message). A statement is deleted only inside a function, and an assignment
only when every local name it binds was bound before (else the mutant merely dies of a
NameError).
"""

from __future__ import annotations

import ast
import re
from bisect import bisect_right
from collections.abc import Iterator
from dataclasses import dataclass

from bench.mutate.model import Mutant, Ranker, compact, stable_id, unique_ids

LOG_NAMES = frozenset({"log", "logger", "logging", "_log", "LOG", "LOGGER"})
LOG_METHODS = frozenset(
    {"debug", "info", "warning", "warn", "error", "exception", "critical", "fatal", "log"}
)
MESSAGE_FUNCTIONS = frozenset({"__repr__", "__str__", "__format__"})
_SKIP_FIELDS = frozenset({"annotation", "returns", "decorator_list", "type_comment"})

_CMP_TEXT: dict[type[ast.cmpop], str] = {
    ast.Lt: "<",
    ast.LtE: "<=",
    ast.Gt: ">",
    ast.GtE: ">=",
    ast.Eq: "==",
    ast.NotEq: "!=",
    ast.Is: "is",
    ast.IsNot: "is not",
    ast.In: "in",
    ast.NotIn: "not in",
}
_CMP_PATTERN: dict[type[ast.cmpop], str] = {
    ast.Lt: r"<(?!=)",
    ast.LtE: r"<=",
    ast.Gt: r">(?!=)",
    ast.GtE: r">=",
    ast.Eq: r"==",
    ast.NotEq: r"!=",
    ast.Is: r"\bis\b(?!\s+not\b)",
    ast.IsNot: r"\bis\s+not\b",
    ast.In: r"(?<!not )\bin\b",
    ast.NotIn: r"\bnot\s+in\b",
}
#: each comparison and what it becomes
CMP_FLIPS: dict[type[ast.cmpop], tuple[type[ast.cmpop], ...]] = {
    ast.Lt: (ast.LtE, ast.Gt),
    ast.LtE: (ast.Lt, ast.GtE),
    ast.Gt: (ast.GtE, ast.Lt),
    ast.GtE: (ast.Gt, ast.LtE),
    ast.Eq: (ast.NotEq,),
    ast.NotEq: (ast.Eq,),
    ast.Is: (ast.IsNot,),
    ast.IsNot: (ast.Is,),
    ast.In: (ast.NotIn,),
    ast.NotIn: (ast.In,),
}
#: the binary operations whose operands are swapped
SWAP_OPS: dict[type[ast.operator], str] = {
    ast.Sub: "-",
    ast.Div: "/",
    ast.FloorDiv: "//",
    ast.Mod: "%",
    ast.Pow: "**",
    ast.LShift: "<<",
    ast.RShift: ">>",
    ast.MatMult: "@",
}
_ATOMS = (ast.Name, ast.Attribute, ast.Subscript, ast.Call, ast.List, ast.Tuple, ast.Dict)


@dataclass
class _Text:
    """The source as bytes, addressed by ast positions (1-based line, UTF-8 byte column)."""

    data: bytes
    starts: list[int]

    @classmethod
    def of(cls, source: str) -> _Text:
        data = source.encode("utf-8")
        starts = [0]
        for m in re.finditer(rb"\n", data):
            starts.append(m.end())
        return cls(data, starts)

    def offset(self, line: int, col: int) -> int:
        return self.starts[line - 1] + col

    def pos(self, offset: int) -> tuple[int, int]:
        line = bisect_right(self.starts, offset)
        return line, offset - self.starts[line - 1]

    def span(self, node: ast.AST) -> tuple[int, int]:
        a = self.offset(node.lineno, node.col_offset)  # type: ignore[attr-defined]
        b = self.offset(node.end_lineno, node.end_col_offset)  # type: ignore[attr-defined]
        return a, b

    def seg(self, a: int, b: int) -> str:
        return self.data[a:b].decode("utf-8")

    def src(self, node: ast.AST) -> str:
        return self.seg(*self.span(node))


def _blank_comments(gap: str) -> str:
    """The text between two operands with any comment blanked out (same length)."""
    return re.sub(r"#[^\n]*", lambda m: " " * len(m.group()), gap)


def _replace_in_gap(gap: str, pattern: str, new: str) -> str | None:
    found = list(re.finditer(pattern, _blank_comments(gap)))
    if len(found) != 1:
        return None
    m = found[0]
    return gap[: m.start()] + new + gap[m.end() :]


def _is_message(node: ast.AST) -> bool:
    """An expression that only builds a message string."""
    if isinstance(node, ast.JoinedStr):
        return True
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return True
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Mod | ast.Add):
        return _is_message(node.left)
    return (
        isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and node.func.attr in ("format", "join")
        and isinstance(node.func.value, ast.Constant)
        and isinstance(node.func.value.value, str)
    )


def _is_logging(node: ast.AST) -> bool:
    if not isinstance(node, ast.Call):
        return False
    f = node.func
    if isinstance(f, ast.Name):
        return f.id == "print"
    if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name):
        if f.value.id in LOG_NAMES and f.attr in LOG_METHODS:
            return True
        return f.value.id == "warnings" and f.attr == "warn"
    return False


def _message_only_call(node: ast.AST) -> bool:
    """A call statement whose arguments are all messages (``errors.append(f"...")``)."""
    if not isinstance(node, ast.Call):
        return False
    args = [*node.args, *(k.value for k in node.keywords)]
    return bool(args) and all(_is_message(a) for a in args)


def _skip(node: ast.AST) -> bool:
    """Nodes whose subtree is never mutated (see the module docstring)."""
    if isinstance(node, ast.Assert | ast.Raise | ast.JoinedStr | ast.Global | ast.Nonlocal):
        return True
    if isinstance(node, ast.Expr) and (
        isinstance(node.value, ast.Constant) or _is_logging(node.value)
    ):
        return True  # docstrings and other bare constants, logging statements
    if _is_logging(node) or _is_message(node):
        return True
    if isinstance(node, ast.Assign | ast.AnnAssign | ast.AugAssign):
        targets = node.targets if isinstance(node, ast.Assign) else [node.target]
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return True
    if isinstance(node, ast.If):
        t = node.test
        name = t.id if isinstance(t, ast.Name) else t.attr if isinstance(t, ast.Attribute) else ""
        if name == "TYPE_CHECKING":
            return True
    if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
        return node.name in MESSAGE_FUNCTIONS
    return False


def _names(target: ast.AST) -> Iterator[str]:
    """Local names an assignment target binds (attributes and subscripts bind none)."""
    if isinstance(target, ast.Name):
        yield target.id
    elif isinstance(target, ast.Tuple | ast.List):
        for t in target.elts:
            yield from _names(t)
    elif isinstance(target, ast.Starred):
        yield from _names(target.value)


class _Bindings:
    """The lines where each local name of one function is bound."""

    def __init__(self, fn: ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda) -> None:
        self.lines: dict[str, list[int]] = {}
        self.always: set[str] = set()
        a = fn.args
        for arg in [*a.posonlyargs, *a.args, *a.kwonlyargs, a.vararg, a.kwarg]:
            if arg is not None:
                self.always.add(arg.arg)
        body = fn.body if isinstance(fn.body, list) else [fn.body]
        for stmt in body:
            self._scan(stmt)

    def _add(self, name: str, line: int) -> None:
        self.lines.setdefault(name, []).append(line)

    def _scan(self, node: ast.AST) -> None:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            self._add(node.name, node.lineno)
            return  # its own scope
        if isinstance(node, ast.Lambda | ast.ListComp | ast.SetComp | ast.DictComp):
            return
        if isinstance(node, ast.Global | ast.Nonlocal):
            self.always.update(node.names)
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                for n in _names(t):
                    self._add(n, node.lineno)
        elif isinstance(node, ast.AnnAssign | ast.AugAssign | ast.For | ast.AsyncFor):
            for n in _names(node.target):
                self._add(n, node.lineno)
        elif isinstance(node, ast.withitem) and node.optional_vars is not None:
            for n in _names(node.optional_vars):
                self._add(n, node.optional_vars.lineno)
        elif isinstance(node, ast.NamedExpr):
            self._add(node.target.id, node.lineno)
        elif isinstance(node, ast.ExceptHandler) and node.name:
            self._add(node.name, node.lineno)
        elif isinstance(node, ast.Import | ast.ImportFrom):
            for alias in node.names:
                self._add((alias.asname or alias.name).split(".")[0], node.lineno)
        for child in ast.iter_child_nodes(node):
            self._scan(child)

    def bound_before(self, name: str, line: int) -> bool:
        return name in self.always or any(x < line for x in self.lines.get(name, ()))


def _reach(stmt: ast.stmt) -> tuple[int, int]:
    """The lines whose execution means ``stmt`` ran: a compound statement's header only."""
    end: int | None = stmt.end_lineno
    if isinstance(stmt, ast.If | ast.While):
        end = stmt.test.end_lineno
    elif isinstance(stmt, ast.For | ast.AsyncFor):
        end = stmt.iter.end_lineno
    elif isinstance(stmt, ast.With | ast.AsyncWith):
        end = stmt.items[-1].context_expr.end_lineno
    elif isinstance(stmt, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef | ast.Try):
        end = stmt.body[0].lineno - 1 if stmt.body else stmt.lineno
    return stmt.lineno, max(stmt.lineno, end or stmt.lineno)


def _number(value: float) -> str:
    text = repr(value)
    return f"({text})" if value < 0 else text


def _const_variants(value: int | float) -> list[tuple[str, int | float]]:
    if isinstance(value, int):
        cands: list[tuple[str, int | float]] = [
            ("x0.5", value // 2),
            ("x2", value * 2),
            ("+1", value + 1),
            ("-1", value - 1),
        ]
    else:
        cands = [
            ("x0.5", value * 0.5),
            ("x2", value * 2.0),
            ("+1", value + 1.0),
            ("-1", value - 1.0),
        ]
    out: list[tuple[str, int | float]] = []
    seen = {value}
    for label, v in cands:
        if v not in seen:
            seen.add(v)
            out.append((label, v))
    return out


class _Finder:
    def __init__(self, source: str, file: str, operators: frozenset[str] | None) -> None:
        self.text = _Text.of(source)
        self.file = file
        self.ops = operators
        self.out: list[Mutant] = []
        self.rankers: dict[str, Ranker] = {}

    # -- recording ------------------------------------------------------------------------
    def add(
        self,
        op: str,
        variant: str,
        context: str,
        span: tuple[int, int],
        replacement: str,
        scope: str,
        stmt: ast.stmt | None,
        shown: tuple[str, str] | None = None,
    ) -> None:
        if self.ops is not None and op not in self.ops:
            return
        a, b = span
        original = self.text.seg(a, b)
        lost = original.count("\n") - replacement.count("\n")
        if lost > 0:  # keep the line count: pad inside brackets, or after a statement
            replacement = (
                replacement + "\n" * lost if op == "del" else f"({replacement}" + "\n" * lost + ")"
            )
        rank = self.rankers.setdefault(scope, Ranker()).rank(op, variant, context)
        ident = stable_id(self.file, scope, op, f"{op}|{variant}|{context}|{rank}")
        line, col = self.text.pos(a)
        end_line, end_col = self.text.pos(b)
        before, after = shown or (original, replacement)
        reach = _reach(stmt) if stmt is not None else (line, end_line)
        self.out.append(
            Mutant(
                ident,
                self.file,
                scope,
                op,
                line,
                col,
                end_line,
                end_col,
                compact(before),
                compact(after),
                reach,
                replacement=replacement,
            )
        )

    # -- walking --------------------------------------------------------------------------
    def walk(
        self,
        node: ast.AST,
        scope: str,
        stmt: ast.stmt | None,
        fn: _Bindings | None,
        returns_none: bool,
        parent: ast.AST | None,
    ) -> None:
        if _skip(node):
            return
        if isinstance(node, ast.stmt):
            stmt = node
            if fn is not None:
                self.statement(node, scope, fn, returns_none)
            if isinstance(node, ast.If | ast.While):
                self.negate(node.test, scope, node)
        if isinstance(node, ast.expr):
            self.expression(node, scope, stmt, parent)
        child_scope, child_fn, child_none = scope, fn, returns_none
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            child_scope = node.name if scope == "<module>" else f"{scope}.{node.name}"
            if isinstance(node, ast.ClassDef):
                child_fn, child_none = None, False
            else:
                child_fn = _Bindings(node)
                ann = ast.unparse(node.returns) if node.returns is not None else ""
                gen = any(isinstance(n, ast.Yield | ast.YieldFrom) for n in ast.walk(node))
                child_none = not gen and ("None" in ann or "Optional" in ann)
        for name, value in ast.iter_fields(node):
            if name in _SKIP_FIELDS:
                continue
            # default values belong to the enclosing scope; the body to the new one
            inner = name in ("body", "orelse", "handlers", "finalbody") and child_scope != scope
            s, f, r = (child_scope, child_fn, child_none) if inner else (scope, fn, returns_none)
            for child in value if isinstance(value, list) else [value]:
                if isinstance(child, ast.AST):
                    self.walk(child, s, stmt, f, r, node)

    def statement(self, node: ast.stmt, scope: str, fn: _Bindings, returns_none: bool) -> None:
        t = self.text
        if isinstance(node, ast.Expr):
            v = node.value
            if isinstance(v, ast.Call) and not _message_only_call(v):
                self.add("del", "", compact(t.src(node)), t.span(node), "pass", scope, node)
        elif isinstance(node, ast.Assign | ast.AugAssign | ast.AnnAssign):
            if isinstance(node, ast.AnnAssign) and node.value is None:
                return
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if isinstance(node, ast.AugAssign) or all(
                fn.bound_before(n, node.lineno) for tg in targets for n in _names(tg)
            ):
                self.add("del", "", compact(t.src(node)), t.span(node), "pass", scope, node)
        elif isinstance(node, ast.Return) and returns_none and node.value is not None:
            v = node.value
            if not (isinstance(v, ast.Constant) and v.value is None):
                src = t.src(v)
                self.add(
                    "ret",
                    "",
                    compact(src),
                    t.span(v),
                    "None",
                    scope,
                    node,
                    (f"return {src}", "return None"),
                )

    def negate(self, test: ast.expr, scope: str, stmt: ast.stmt | None) -> None:
        src = self.text.src(test)
        self.add("neg", "", compact(src), self.text.span(test), f"not ({src})", scope, stmt)

    def expression(
        self, node: ast.expr, scope: str, stmt: ast.stmt | None, parent: ast.AST | None
    ) -> None:
        t = self.text
        if isinstance(node, ast.Constant):
            v = node.value
            ctx = compact(t.src(parent)) if isinstance(parent, ast.expr) else compact(t.src(node))
            if isinstance(v, bool):
                self.add("const", "not", ctx, t.span(node), repr(not v), scope, stmt)
            elif isinstance(v, int | float):
                for label, new in _const_variants(v):
                    self.add("const", label, ctx, t.span(node), _number(new), scope, stmt)
        elif isinstance(node, ast.Compare):
            self.compare(node, scope, stmt)
        elif isinstance(node, ast.BoolOp):
            self.boolop(node, scope, stmt)
        elif isinstance(node, ast.IfExp):
            self.negate(node.test, scope, stmt)
        elif isinstance(node, ast.BinOp) and type(node.op) in SWAP_OPS:
            self.swap(node, scope, stmt)
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("min", "max")
        ):
            other = "max" if node.func.id == "min" else "min"
            src = t.src(node)
            a, b = t.span(node)
            fa, fb = t.span(node.func)
            shown = (src, other + t.seg(fb, b))
            self.add("minmax", "", compact(src), (fa, fb), other, scope, stmt, shown)

    def _spliced(self, node: ast.expr, gaps: list[tuple[int, int, str]]) -> str:
        """The node's text with some gaps (absolute offsets) replaced."""
        a, b = self.text.span(node)
        out, at = [], a
        for ga, gb, new in gaps:
            out += [self.text.seg(at, ga), new]
            at = gb
        out.append(self.text.seg(at, b))
        return "".join(out)

    def compare(self, node: ast.Compare, scope: str, stmt: ast.stmt | None) -> None:
        t = self.text
        src = compact(t.src(node))
        operands = [node.left, *node.comparators]
        for k, op in enumerate(node.ops):
            ga, gb = t.span(operands[k])[1], t.span(operands[k + 1])[0]
            gap = t.seg(ga, gb)
            for new in CMP_FLIPS[type(op)]:
                repl = _replace_in_gap(gap, _CMP_PATTERN[type(op)], _CMP_TEXT[new])
                if repl is None:
                    continue
                text = self._spliced(node, [(ga, gb, repl)])
                variant = f"{k}:{_CMP_TEXT[type(op)]}>{_CMP_TEXT[new]}"
                self.add("cmp", variant, src, t.span(node), text, scope, stmt)

    def boolop(self, node: ast.BoolOp, scope: str, stmt: ast.stmt | None) -> None:
        t = self.text
        old, new = ("and", "or") if isinstance(node.op, ast.And) else ("or", "and")
        gaps = []
        for left, right in zip(node.values, node.values[1:], strict=False):
            ga, gb = t.span(left)[1], t.span(right)[0]
            repl = _replace_in_gap(t.seg(ga, gb), rf"\b{old}\b", new)
            if repl is None:
                return
            gaps.append((ga, gb, repl))
        text = self._spliced(node, gaps)
        self.add("bool", f"{old}>{new}", compact(t.src(node)), t.span(node), text, scope, stmt)

    def swap(self, node: ast.BinOp, scope: str, stmt: ast.stmt | None) -> None:
        t = self.text
        if isinstance(node.op, ast.Mod) and _is_message(node.left):
            return
        left, right = t.src(node.left), t.src(node.right)
        if compact(left) == compact(right):
            return  # a - a: the swap changes nothing

        def wrap(n: ast.expr, s: str) -> str:
            plain = isinstance(n, _ATOMS) or (
                isinstance(n, ast.Constant) and not isinstance(n.value, str)
            )
            return s if plain else f"({s})"

        text = f"{wrap(node.right, right)} {SWAP_OPS[type(node.op)]} {wrap(node.left, left)}"
        self.add(
            "swap", SWAP_OPS[type(node.op)], compact(t.src(node)), t.span(node), text, scope, stmt
        )


def python_mutants(source: str, file: str, operators: frozenset[str] | None = None) -> list[Mutant]:
    """Every mutant of one Python source, in file order (``file``: the name used in ids).

    ``operators`` restricts the operators (keys of :data:`bench.mutate.model.OPERATORS`).
    Raises SyntaxError for a file that does not parse.
    """
    tree = ast.parse(source, filename=file)
    finder = _Finder(source, file, operators)
    for node in tree.body:
        finder.walk(node, "<module>", None, None, False, tree)
    found = sorted(finder.out, key=lambda m: (m.line, m.col, m.end_line, m.end_col))
    return unique_ids(found)


def apply(source: str, mutant: Mutant) -> str:
    """The source with ``mutant`` applied."""
    t = _Text.of(source)
    a = t.offset(mutant.line, mutant.col)
    b = t.offset(mutant.end_line, mutant.end_col)
    return (t.data[:a] + mutant.replacement.encode("utf-8") + t.data[b:]).decode("utf-8")
