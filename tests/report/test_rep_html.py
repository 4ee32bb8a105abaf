"""``index.html``: failed checks first with their YAML line, names escaped, the CAN frames round
the first failure decoded and E2E-checked, links, the trace table, and ``bench show --html``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import rep_synth

from bench.cli import EXIT_FAILED, main
from bench.report import CheckResult, ScenarioResult
from bench.report.files import file_stem
from bench.report.html import (
    INDEX_HTML,
    check_frames,
    load_requirements,
    page,
    scan_log,
    trace_table,
)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    d, _ = rep_synth.report_dir(tmp_path_factory.mktemp("page"))
    return d, (d / INDEX_HTML).read_text(encoding="utf-8")


def _section(text: str) -> str:
    return text[text.index('<section class="scenario"') :]


def test_the_failed_check_comes_first_with_its_yaml_line(report: tuple[Path, str]) -> None:
    text = _section(report[1])
    fail = text.index("<td>tracking</td>")
    ok = text.index("<td>final_state</td>")
    assert fail < ok
    row = text[fail : text.index("</tr>", fail)]
    assert "FAIL" in row and "scenarios/evil.yaml:31" in row and rep_synth.REQ in row
    assert "2.000" in row  # where it failed


def test_names_and_messages_are_escaped(report: tuple[Path, str]) -> None:
    text = report[1]
    assert "<script>alert" not in text
    assert "evil&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt;&amp;name" in text
    assert "&lt;elbow&gt;" in text and "<elbow>" not in text
    assert "faulty:&lt;x&gt;" in text
    # the only script is the page's own image counter
    assert text.count("<script>") == 1


def test_the_summary_row_has_the_run_figures(report: tuple[Path, str]) -> None:
    summary = report[1][report[1].index("<table class='summary'>") :]
    row = summary[: summary.index("</tr>", summary.index("<tbody>"))]
    cells = re.findall(r"<td[^>]*>(.*?)</td>", row)
    assert cells[1:] == ["FAIL", "1/2", "4.00", "1.50", "321", "12.5", "3"]


def test_the_frame_window_is_decoded_and_the_forged_crc_fails_e2e(
    report: tuple[Path, str],
) -> None:
    text = report[1]
    frames = text[text.index("<table class='frames'>") :]
    frames = frames[: frames.index("</table>")]
    assert "CAN frames 1.500-2.500 s, around the first failure at 2.000 s" in text
    rows = re.findall(r"<tr class='([^']*)'>(.*?)</tr>", frames, re.S)
    bad = [r for cls, r in rows if cls.startswith("bad")]
    assert len(bad) == 1
    assert re.search(r"FAIL crc: Hmi_SessionCommand\.CRC: CRC 0x[0-9A-F]{2}, expected 0x", bad[0])
    assert "Command=Start" in bad[0]  # decoded all the same, for the reader
    good = [r for cls, r in rows if cls == "ok"]
    assert any("Controller_State" in r and "State=Running" in r for r in good)
    times = [float(m) for m in re.findall(r"<td class='num'>([0-9.]+)</td>", frames)]
    assert times and min(times) >= 1.5 and max(times) <= 2.5


def test_check_frames_flags_a_skipped_counter_as_the_port_does(tmp_path: Path) -> None:
    import can

    rep_synth.write_log(tmp_path / "x.log", bad_crc_at_s=None)
    msgs = [m for m in can.LogReader(str(tmp_path / "x.log")) if m.arbitration_id == 24][:5]
    del msgs[2]  # one Controller_State lost
    verdicts = [f.e2e for f in check_frames(msgs)]
    assert verdicts == ["ok", "ok", "counter_skipped", "ok"]


def test_the_timeline_has_states_commands_and_the_failure(report: tuple[Path, str]) -> None:
    text = report[1]
    tl = text[text.index("<h3>Timeline</h3>") : text.index("<table class='frames'>")]
    assert "Ready" in tl and "Running" in tl
    assert re.search(r"<td>HMI</td><td>Setup</td>", tl)
    assert re.search(r"<td>HMI</td><td>Start</td><td>mode PassiveSync", tl)
    assert re.search(r"<td>failures</td><td>tracking</td>", tl)


def test_the_hmi_commands_are_the_edges_of_the_command_signal(tmp_path: Path) -> None:
    rep_synth.write_log(tmp_path / "x.log", bad_crc_at_s=None)
    scan = scan_log(tmp_path / "x.log")
    assert [(round(c.t_s, 3), c.command) for c in scan.commands] == [
        (0.101, "Setup"),
        (1.001, "Start"),
    ]


def test_the_page_links_the_log_and_the_record(report: tuple[Path, str]) -> None:
    d, text = report
    base = file_stem(rep_synth.NAME)
    for name in (f"{base}.log", f"{base}.npz", f"{base}.json"):
        assert f"<a href='{name}'>{name}</a>" in text
        assert (d / name).is_file()


def test_the_plots_are_inline_images(report: tuple[Path, str]) -> None:
    assert report[1].count('src="data:image/png;base64,') >= 2


def test_the_trace_table_maps_requirements_to_checks_and_verdicts(
    report: tuple[Path, str],
) -> None:
    text = report[1]
    trace = text[text.index("<section id='trace'>") :]
    row = trace[trace.index(f"<td class='req'>{rep_synth.REQ}</td>") :]
    row = row[: row.index("</tr>")]
    assert "<td>FAIL</td>" in row and "tracking" in row and "scenarios/evil.yaml:31" in row


def test_the_trace_table_shows_statements_and_passes_when_every_check_passed() -> None:
    ok = ScenarioResult(
        "a",
        checks=(
            CheckResult("x", 1.0, 2.0, "mm", True, requirements=("R-1", "R-2")),
            CheckResult("y", 3.0, 2.0, "mm", False, requirements=("R-2",)),
        ),
    )
    table = trace_table([ok], {"R-1": "The handle <stops>."})
    r1 = table[table.index("<td class='req'>R-1</td>") :]
    assert r1[: r1.index("</tr>")].count("PASS") == 2
    assert "The handle &lt;stops&gt;." in r1
    r2 = table[table.index("<td class='req'>R-2</td>") :]
    assert "<td>FAIL</td>" in r2[: r2.index("</tr>")]
    assert trace_table([ScenarioResult("b", checks=(CheckResult("z", 1, 2, "", True),))], {}) == ""


def test_requirements_file_is_read_and_its_absence_tolerated(tmp_path: Path) -> None:
    assert load_requirements(tmp_path / "none.yaml") == {}
    f = tmp_path / "requirements.yaml"
    f.write_text("- {id: R-1, statement: Stop within 100 ms}\n- {id: R-2}\n", encoding="utf-8")
    assert load_requirements(f) == {"R-1": "Stop within 100 ms", "R-2": ""}
    f.write_text("requirements:\n  - {id: R-3, statement: s}\n", encoding="utf-8")
    assert load_requirements(f) == {"R-3": "s"}
    f.write_text(": not yaml: [", encoding="utf-8")
    assert load_requirements(f) == {}


def test_a_partial_run_says_so_and_an_empty_one_has_a_page() -> None:
    text = page([], [], finished=False, statements={})
    assert "not finished: the report may be partial" in text
    assert "<table class='summary'>" in text


def test_show_html_regenerates_the_page(
    report: tuple[Path, str], capsys: pytest.CaptureFixture[str]
) -> None:
    d, before = report
    (d / INDEX_HTML).unlink()
    assert main(["show", str(d)]) == EXIT_FAILED  # the plain table, as before: no page
    assert not (d / INDEX_HTML).exists()
    assert main(["show", str(d), "--html"]) == EXIT_FAILED
    assert f"page: {d / INDEX_HTML}" in capsys.readouterr().out
    after = (d / INDEX_HTML).read_text(encoding="utf-8")
    strip = re.compile(r"updated [0-9TZ:-]+")
    assert strip.sub("", after) == strip.sub("", before)


def test_a_damaged_record_is_named_on_the_page(tmp_path: Path) -> None:
    from bench.report.html import write_index
    from bench.report.json_report import write_report_json

    r = rep_synth.result(name="broken")
    write_report_json(tmp_path / "report.json", [r], finished=True)
    stem = r.file_stem  # the report maps the id to its files
    (tmp_path / f"{stem}.npz").write_bytes(b"not a zip")
    (tmp_path / f"{stem}.json").write_text("{}", encoding="utf-8")
    text = write_index(tmp_path).read_text(encoding="utf-8")
    assert f"cannot read the run record {stem}.npz" in text
