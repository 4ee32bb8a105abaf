"""Every broken fixture is rejected in the phase, at the line and with the message its first line
(``# expect: PHASE LINE: fragment``) says, both by the loader and by ``bench validate``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from bench.cli import EXIT_INVALID, main
from bench.errors import ScenarioError
from bench.scenario import load_scenario, phase_of

BROKEN = Path(__file__).parent / "broken"
FILES = sorted(BROKEN.glob("*.yaml"))
EXPECT = re.compile(r"^# expect: (yaml|schema|params|semantic) (\d+): (.+)$")


def _expectation(path: Path) -> tuple[str, int, str]:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    m = EXPECT.match(first)
    assert m, f"{path.name}: first line must be '# expect: PHASE LINE: fragment', got {first!r}"
    return m.group(1), int(m.group(2)), m.group(3)


def test_there_are_enough_broken_files() -> None:
    assert len(FILES) >= 20
    phases = {_expectation(p)[0] for p in FILES}
    assert phases == {"yaml", "schema", "params", "semantic"}


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_loader_rejects_in_the_expected_phase_and_line(path: Path) -> None:
    phase, line, fragment = _expectation(path)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    err = info.value
    assert phase_of(err) == phase, str(err)
    assert err.line == line, str(err)
    assert err.path == str(path)
    assert fragment in str(err)
    assert str(err).startswith(f"{path}:{line}: ")


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_bench_validate_prints_file_line_and_exits_2(
    path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _, line, fragment = _expectation(path)
    assert main(["validate", str(path)]) == EXIT_INVALID
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 1, out
    assert out[0].startswith(f"{path}:{line}: ")
    assert fragment in out[0]


def test_bench_validate_reports_every_broken_file_of_a_directory(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["validate", str(BROKEN)]) == EXIT_INVALID
    out = capsys.readouterr().out.splitlines()
    assert len(out) == len(FILES)
    for path in FILES:
        _, line, _ = _expectation(path)
        assert any(o.startswith(f"{path}:{line}: ") for o in out), path.name
