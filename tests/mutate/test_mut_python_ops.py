"""The Python mutation operators: exactly the mutants they should make, ids that survive an
unrelated edit, and mutated sources that still compile with the same line count."""

from __future__ import annotations

import random
import textwrap

import pytest

from bench.errors import InputError
from bench.mutate.discover import parse_operators, python_mutants_of, select
from bench.mutate.model import Mutant
from bench.mutate.package import controller_files
from bench.mutate.python_ops import apply, python_mutants


def mutants(src: str, ops: str | None = None) -> list[Mutant]:
    return python_mutants(textwrap.dedent(src), "snippet.py", parse_operators(ops))


def changes(src: str, ops: str | None = None) -> list[tuple[str, str, str]]:
    return [(m.operator, m.original, m.mutated) for m in mutants(src, ops)]


def test_numeric_constants_are_halved_doubled_and_moved_by_one() -> None:
    assert changes("def f(x):\n    return x * 0.5\n", "const") == [
        ("const", "0.5", "0.25"),
        ("const", "0.5", "1.0"),
        ("const", "0.5", "1.5"),
        ("const", "0.5", "(-0.5)"),
    ]


def test_integer_constants_stay_integers_and_no_variant_repeats() -> None:
    # 1 // 2 == 0 == 1 - 1: one mutant for both
    assert changes("def f(x):\n    return x[1]\n", "const") == [
        ("const", "1", "0"),
        ("const", "1", "2"),
    ]
    assert [m.mutated for m in mutants("def f(x):\n    return x + 0\n", "const")] == [
        "1",
        "(-1)",
    ]


def test_booleans_are_flipped() -> None:
    assert changes("def f(x=True):\n    return x\n", "const") == [("const", "True", "False")]


def test_comparisons_flip_to_their_neighbours() -> None:
    assert changes("def f(a, b):\n    return a < b\n", "cmp") == [
        ("cmp", "a < b", "a <= b"),
        ("cmp", "a < b", "a > b"),
    ]
    assert changes("def f(a, b):\n    return a is not b\n", "cmp") == [
        ("cmp", "a is not b", "a is b")
    ]
    assert changes("def f(a, b):\n    return a not in b\n", "cmp") == [
        ("cmp", "a not in b", "a in b")
    ]


def test_each_link_of_a_chained_comparison_flips_alone() -> None:
    got = [m.mutated for m in mutants("def f(a, b, c):\n    return a < b == c\n", "cmp")]
    assert got == ["a <= b == c", "a > b == c", "a < b != c"]


def test_and_or_swap_every_link() -> None:
    assert changes("def f(a, b, c):\n    return a and b and c\n", "bool") == [
        ("bool", "a and b and c", "a or b or c")
    ]


def test_conditions_of_if_elif_while_and_ternaries_are_negated() -> None:
    src = """
    def f(a, b):
        if a:
            return 1
        elif b > 2:
            return 2
        while a:
            a = a - 1
        return 3 if a else 4
    """
    assert [(m.original, m.mutated) for m in mutants(src, "neg")] == [
        ("a", "not (a)"),
        ("b > 2", "not (b > 2)"),
        ("a", "not (a)"),
        ("a", "not (a)"),
    ]


def test_statements_are_deleted_only_where_the_mutant_still_runs() -> None:
    src = """
    def f(self, x):
        y = x + 1
        self.count = y
        self.items.append(y)
        y = y * 2
        y += 1
        return y
    """
    assert [m.original for m in mutants(src, "del")] == [
        "self.count = y",
        "self.items.append(y)",
        "y = y * 2",
        "y += 1",
    ]  # not the first binding of y: that mutant would only die of a NameError


def test_return_becomes_none_only_where_none_type_checks() -> None:
    src = """
    def f(x) -> int | None:
        return x + 1
    def g(x) -> int:
        return x + 1
    """
    assert changes(src, "ret") == [("ret", "return x + 1", "return None")]


def test_non_commutative_operands_are_swapped_and_min_max_exchanged() -> None:
    src = """
    def f(a, b):
        return (a - b) / max(a, b) + a ** 2 - (a - a)
    """
    assert changes(src, "swap,minmax") == [
        ("swap", "(a - b) / max(a, b)", "max(a, b) / (a - b)"),
        # the left operand keeps its grouping: parentheses where it is not an atom
        (
            "swap",
            "(a - b) / max(a, b) + a ** 2 - (a - a)",
            "(a - a) - ((a - b) / max(a, b) + a ** 2)",
        ),
        ("swap", "a - b", "b - a"),
        ("minmax", "max(a, b)", "min(a, b)"),
        ("swap", "a ** 2", "2 ** a"),
    ]


def test_docstrings_annotations_logging_messages_and_asserts_are_left_alone() -> None:
    src = '''
    """Module docstring 1."""
    __all__ = ["f"]
    log = None

    def f(x: int = 3) -> float:
        """Doc 2."""
        assert x > 0
        log.warning("x is %d of %d", x, 5)
        msg = f"{x + 1} of {2}"
        print(x - 1)
        self.errors.append(f"bad {x}")
        if x > 9:
            raise ValueError(f"too big {x * 2}")
        return msg
    '''
    got = changes(src)
    assert ("const", "3", "1") in got  # the default value is code
    assert all("2" not in o for _, o, _ in got if _ == "const"), got
    assert {o for _, o, _ in got} == {"3", "x > 9", "9"}, got


def test_mutated_sources_compile_and_keep_their_line_count() -> None:
    src = """
    def f(self, a, b):
        x = (a
             - b)
        self.x = min(a,
                     b)
        if (a < b
                and b > 0):
            self.call(a,
                      b)
        return x
    """
    src = textwrap.dedent(src)
    ms = python_mutants(src, "snippet.py")
    assert {m.operator for m in ms} >= {"del", "swap", "minmax", "neg", "cmp", "bool", "const"}
    for m in ms:
        out = apply(src, m)
        compile(out, "snippet.py", "exec")
        assert out.count("\n") == src.count("\n"), m


def test_every_controller_mutant_compiles() -> None:
    ms = python_mutants_of()
    sources = {p.name: p.read_text(encoding="utf-8") for p in controller_files()}
    sample = random.Random(7).sample(ms, 150)
    for m in sample:
        compile(apply(sources[m.file], m), m.file, "exec")
    assert len({m.id for m in ms}) == len(ms)
    assert [m.index for m in ms] == list(range(1, len(ms) + 1))


def test_ids_survive_an_unrelated_edit_elsewhere_in_the_file() -> None:
    before = """
    def f(a, b):
        if a < b:
            return a - b
        return 0

    def g(x):
        return x > 3
    """
    after = """
    import math

    def f(a, b):
        c = math.pi  # a new line in f, away from the mutated nodes
        if a < b:
            return a - b
        return 0

    def h():
        return 2 * 7

    def g(x):
        return x > 3
    """
    ids_before = {m.id: m for m in mutants(before)}
    ids_after = {m.id: m for m in mutants(after)}
    assert set(ids_before) <= set(ids_after)
    for ident, m in ids_before.items():
        assert (ids_after[ident].original, ids_after[ident].mutated) == (m.original, m.mutated)
        assert ids_after[ident].line != m.line  # the same mutant, moved


def test_identical_nodes_of_one_function_get_distinct_ids() -> None:
    ms = mutants("def f(a, b):\n    return (a < b, a < b)\n", "cmp")
    assert len(ms) == 4 and len({m.id for m in ms}) == 4
    assert ms[0].id.startswith("snippet.py:f:cmp:")


def test_ids_name_the_file_scope_and_operator() -> None:
    src = "class C:\n    def m(self, a):\n        def inner():\n            return a - 1\n"
    (m,) = mutants(src, "swap")
    file, scope, op, digest = m.id.split(":")
    assert (file, scope, op, len(digest)) == ("snippet.py", "C.m.inner", "swap", 6)


def test_unknown_operator_and_unknown_id_are_input_errors() -> None:
    with pytest.raises(InputError, match="unknown operator 'cpm'; did you mean 'cmp'"):
        parse_operators("cpm")
    ms = mutants("def f(a, b):\n    return a < b\n")
    with pytest.raises(InputError, match="no such mutant; did you mean"):
        select(ms, only=[ms[0].id[:-1] + "z"])


def test_the_selection_is_a_seeded_shuffle() -> None:
    ms = mutants("def f(a, b):\n    return (a < b) and (a - 1 > b * 2.5)\n")
    a, b = select(ms, max_count=5, seed=1), select(ms, max_count=5, seed=1)
    assert [m.id for m in a] == [m.id for m in b] and len(a) == 5
    assert [m.id for m in select(ms, seed=2)] != [m.id for m in select(ms, seed=1)]


def test_operators_select_without_renumbering() -> None:
    ms = [m.numbered(i) for i, m in enumerate(mutants("def f(a, b):\n    return a - 1 < b\n"), 1)]
    chosen = select(ms, operators=frozenset({"cmp"}))
    assert {m.operator for m in chosen} == {"cmp"}
    assert sorted(m.index for m in chosen) == [m.index for m in ms if m.operator == "cmp"]
