"""C mutants: one build holds every site; the active id switches the behaviour, from the
environment at load time or by ``bench_mutation_set_active``."""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from bench.errors import InputError
from bench.mutate.c_build import CBuild, build_mutation

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "c" / "speed.c"
BUILD = "cc -shared -fPIC -O0 -I{include} {src}/speed.c -o {out}/libspeed.so -lm"

pytestmark = [
    pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc)"),
    pytest.mark.skipif(
        __import__("importlib").util.find_spec("tree_sitter_c") is None,
        reason="tree-sitter-c is not installed",
    ),
]


@pytest.fixture(scope="module")
def build(tmp_path_factory: pytest.TempPathFactory) -> Iterator[CBuild]:
    b = build_mutation([SOURCE], BUILD, "libspeed.so", workdir=tmp_path_factory.mktemp("c"))
    yield b
    b.cleanup()


def by_change(b: CBuild, original: str, mutated: str, line: int | None = None) -> int:
    found = [m for m in b.mutants if (m.original, m.mutated) == (original, mutated)
             and (line is None or m.line == line)]  # fmt: skip
    assert len(found) == 1, [(m.original, m.mutated, m.line) for m in b.mutants]
    return found[0].index


def test_the_sites_are_in_function_bodies_of_the_source_only(build: CBuild) -> None:
    ops = {m.operator for m in build.mutants}
    assert ops == {"neg", "cmp", "const", "swap", "bool", "del", "minmax"}
    assert {m.file for m in build.mutants} == {"speed.c"}
    assert all(m.id.startswith("speed.c:") for m in build.mutants)
    lines = {m.line for m in build.mutants}
    assert 27 not in lines  # case 3: a case label must stay constant
    assert 11 not in lines  # a static initializer too
    assert [m.index for m in build.mutants] == list(range(1, len(build.mutants) + 1))
    assert len({m.id for m in build.mutants}) == len(build.mutants)


def test_the_active_id_switches_the_behaviour(build: CBuild) -> None:
    lib = ctypes.CDLL(str(build.library))
    lib.bench_mutation_set_active.argtypes = [ctypes.c_int]
    lib.lower.restype = ctypes.c_double
    lib.lower.argtypes = [ctypes.c_double, ctypes.c_double]
    assert lib.bench_mutation_count() == len(build.mutants)

    def at(index: int) -> tuple[int, int, int, int, float]:
        lib.bench_mutation_set_active(index)
        return (lib.clamp_speed(150), lib.clamp_speed(-5), lib.diff(5, 3), lib.both(1, 0),
                lib.lower(1.0, 2.0))  # fmt: skip

    assert at(0) == (100, 0, 2, 0, 1.0)
    assert at(by_change(build, "v > 100", "v < 100"))[0] == 150
    assert at(by_change(build, "100", "200", line=14))[0] == 150
    assert at(by_change(build, "100", "200", line=15))[0] == 200
    assert at(by_change(build, "v < 0", "!(v < 0)"))[1] == -5
    assert at(by_change(build, "a - b", "(b) - (a)"))[2] == -2
    assert at(by_change(build, "a > 0 && b > 0", "a > 0 || b > 0"))[3] == 1
    assert at(by_change(build, "fmin(a, b)", "fmax(a, b)"))[4] == 2.0
    assert at(0) == (100, 0, 2, 0, 1.0)


def test_a_deleted_statement_is_skipped_only_when_active(build: CBuild) -> None:
    script = (
        "import ctypes, sys\n"
        "lib = ctypes.CDLL(sys.argv[1])\n"
        "for _ in range(3): lib.tick()\n"
        "print(lib.get_counter())\n"
    )
    delete = by_change(build, "counter++;", ";")

    def counter(active: int) -> str:
        env = dict(os.environ, BENCH_MUTANT_ID=str(active))  # read when the library loads
        out = subprocess.run([sys.executable, "-c", script, str(build.library)], env=env,
                             capture_output=True, text=True, check=True)  # fmt: skip
        return out.stdout.strip()

    assert counter(0) == "10"  # the third tick hits case 3
    assert counter(delete) == "0"


def test_a_failing_build_names_the_command_and_the_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="the mutation build failed: .*no_such_tool"):
        build_mutation([SOURCE], "no_such_tool {src} {out}", "libspeed.so", workdir=tmp_path)
    with pytest.raises(InputError, match=r"write \{src\} and \{out\}"):
        build_mutation([SOURCE], "cc -shared speed.c", "libspeed.so", workdir=tmp_path)
    with pytest.raises(InputError, match="no such C source"):
        build_mutation([tmp_path / "nope.c"], BUILD, "libspeed.so", workdir=tmp_path)
    assert list(tmp_path.iterdir()) == []  # nothing left behind


def test_a_sil_firmware_spec_makes_the_c_target(tmp_path: Path) -> None:
    from bench.mutate.session import Options, prepare_target

    opts = Options(suite=[], firmware="sil:build/libspeed.so", c_sources=[SOURCE], build=BUILD)
    prep = prepare_target(opts)
    try:
        assert prep.target.kind == "c"
        lib = Path(prep.target.firmware.removeprefix("sil:"))
        assert lib.name == "libspeed.so" and lib.is_file()
        assert prep.mutants and all(m.file == "speed.c" for m in prep.mutants)
    finally:
        prep.cleanup()
    assert not lib.exists()
