"""The table of bad inputs: what a hostile new user types or writes, and what the bench says.

Each row is one input the bench must refuse with a one-line message naming what is at fault
(a file and line, an option, a key), the exit code 2 (or 1 where the input is valid and the
verdict is a failure), and never a traceback. ``tests/cli/test_cli_bad_inputs.py`` runs every
row through ``bench.cli.main`` in a directory of its own; the bus-frame rows are sent to a
bench port by ``tests/cli/test_cli_bad_frames.py``.

Columns: ``id``, ``argv`` (``bench`` options; files are named relative to the row's
directory), ``files`` (name -> text or bytes written there first), ``fragment`` (text the user
reads on stderr or stdout), ``rc``. ``{assets}`` in a file's text is the shipped assets folder.

The scenario fixtures of ``tests/scenario/broken/`` (one bad scenario file each, with its
expected phase, line and message) belong to the same list.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

ASSETS = Path(__file__).resolve().parents[2] / "assets"
RUNS = Path(__file__).resolve().parents[1] / "scenario" / "runs"
DEVICE = (ASSETS / "device.yaml").read_text(encoding="utf-8")
PATIENT = (ASSETS / "patients" / "male_p50.yaml").read_text(encoding="utf-8")
BINDING = (
    (ASSETS / "bindings" / "default.yaml")
    .read_text(encoding="utf-8")
    .replace("dbc: ../trainer.dbc", "dbc: {assets}/trainer.dbc")
)
DBC = (ASSETS / "trainer.dbc").read_text(encoding="utf-8")


@dataclass(frozen=True)
class Bad:
    id: str
    argv: tuple[str, ...]
    fragment: str
    files: dict[str, str | bytes] = field(default_factory=dict)
    rc: int = 2


SCENARIO = """\
name: bad
description: One case of the bad-input table.
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  - wait: {until: "cycles >= 1", timeout_s: 60}
checks:
  - tracking: {max_deg: 0.1}
"""


def _sub(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def scn(old: str = "", new: str = "", extra: str = "") -> str:
    """The base scenario with ``old`` replaced by ``new`` and ``extra`` lines after line 2."""
    text = _sub(SCENARIO, old, new) if old else SCENARIO
    if extra:
        lines = text.splitlines(keepends=True)
        text = "".join([*lines[:2], extra if extra.endswith("\n") else extra + "\n", *lines[2:]])
    return text


def validate(id: str, text: str | bytes, fragment: str) -> Bad:
    return Bad(id, ("validate", "s.yaml"), fragment, {"s.yaml": text})


def dev(old: str, new: str) -> str:
    return _sub(DEVICE, old, new)


def pat(old: str, new: str) -> str:
    return _sub(PATIENT, old, new)


def binding(old: str, new: str) -> str:
    return _sub(BINDING, old, new)


def device_row(id: str, text: str, fragment: str) -> Bad:
    return Bad(id, ("device", "--device", "d.yaml"), fragment, {"d.yaml": text})


def patient_row(id: str, text: str, fragment: str) -> Bad:
    return Bad(id, ("device", "--patient", "p.yaml"), fragment, {"p.yaml": text})


def binding_row(id: str, text: str, fragment: str) -> Bad:
    # the binding is loaded and checked before anything runs
    return Bad(
        id,
        ("run", str(RUNS / "short_sync.yaml"), "--binding", "b.yaml"),
        fragment,
        {"b.yaml": text},
    )


def dbc_row(id: str, text: str | bytes, fragment: str) -> Bad:
    return Bad(id, ("can-budget", "--dbc", "x.dbc"), fragment, {"x.dbc": text})


SHORT = str(RUNS / "short_sync.yaml")

# -- command-line options -------------------------------------------------------------------
CLI = [
    Bad("run-no-paths", ("run",), "the following arguments are required: paths"),
    Bad("run-missing-file", ("run", "nope.yaml"), "nope.yaml: no such file or directory"),
    Bad("run-empty-dir", ("run", "empty"), "no scenario files", {"empty/.keep": ""}),
    Bad("run-bus-unknown-iface", ("run", SHORT, "--bus", "nope::"), "unknown interface 'nope'"),
    Bad("run-bus-typo", ("run", SHORT, "--bus", "virtul"), "did you mean 'virtual'"),
    Bad("run-bus-empty", ("run", SHORT, "--bus", ""), "--bus: bus spec ''"),
    Bad(
        "run-bus-bitrate",
        ("run", SHORT, "--bus", "pcan:PCAN_USBBUS1@fast"),
        "bitrate 'fast' is not a positive integer",
    ),
    Bad(
        "run-bus-bitrate-zero",
        ("run", SHORT, "--bus", "pcan:PCAN_USBBUS1@0"),
        "bitrate '0' is not a positive integer",
    ),
    Bad(
        "run-bus-remote-no-port",
        ("run", SHORT, "--bus", "remote:ws://localhost"),
        "expected remote:ws://HOST:PORT",
    ),
    Bad(
        "run-bus-no-vcan",
        ("run", SHORT, "--bus", "socketcan:nosuchcan9"),
        "no network interface 'nosuchcan9'",
    ),
    Bad(
        "run-firmware-unknown",
        ("run", SHORT, "--firmware", "nope"),
        "--firmware: unknown firmware 'nope' (forms:",
    ),
    Bad(
        "run-firmware-faulty",
        ("run", SHORT, "--firmware", "faulty:nope"),
        "unknown faulty firmware 'nope' (kinds:",
    ),
    Bad(
        "run-firmware-sil-missing",
        ("run", SHORT, "--firmware", "sil:nope.so"),
        "--firmware sil:nope.so: no such file 'nope.so'",
    ),
    Bad(
        "run-firmware-python-missing",
        ("run", SHORT, "--firmware", "python:nomod.x:make"),
        "no Python module 'nomod.x'",
    ),
    Bad("run-seed-negative", ("run", SHORT, "--seed", "-5"), "-5 is outside 0 .. 4294967295"),
    Bad("run-seed-huge", ("run", SHORT, "--seed", str(2**64)), "is outside 0 .. 4294967295"),
    Bad("run-seed-text", ("run", SHORT, "--seed", "abc"), "'abc' is not an integer"),
    Bad("run-seed-float", ("run", SHORT, "--seed", "1.5"), "'1.5' is not an integer"),
    Bad("run-report-file", ("run", SHORT, "--report", "f"), "--report f: is a file", {"f": "x"}),
    Bad(
        "run-report-under-file",
        ("run", SHORT, "--report", "f/sub"),
        "--report f/sub: is under f, which is a file",
        {"f": "x"},
    ),
    Bad("run-max-sim-zero", ("run", SHORT, "--max-sim-s", "0"), "expected a number of seconds > 0"),
    Bad("run-max-sim-nan", ("run", SHORT, "--max-sim-s", "nan"), "expected a number of seconds"),
    Bad("run-max-sim-inf", ("run", SHORT, "--max-sim-s", "inf"), "expected a number of seconds"),
    Bad(
        "run-max-sim-below-timeout",
        ("run", SHORT, "--max-sim-s", "10"),
        "over the limit of 10 s of simulated time",
    ),
    Bad("run-video", ("run", SHORT, "--video", "some"), "invalid choice: 'some'"),
    Bad("run-clock", ("run", SHORT, "--clock", "fast"), "invalid choice: 'fast'"),
    Bad(
        "run-external-virtual-clock",
        ("run", SHORT, "--firmware", "external"),
        "short_sync.yaml:5: firmware 'external' runs on the wall clock: use --clock realtime",
    ),
    Bad(
        "run-param-and-unknown-file",
        ("run", SHORT, "nope.yaml"),
        "nope.yaml: no such file or directory",
    ),
    Bad("run-param-no-equals", ("run", SHORT, "-p", "speed"), "-p 'speed': expected NAME=VALUE"),
    Bad(
        "run-param-unknown",
        ("run", SHORT, "-p", "speed=1"),
        "override of unknown parameter 'speed'",
    ),
    Bad("run-param-bad-yaml", ("run", SHORT, "-p", "x=[1,"), "-p 'x=[1,': cannot read"),
    Bad(
        "run-binding-missing", ("run", SHORT, "--binding", "nope.yaml"), "nope.yaml: file not found"
    ),
    Bad(
        "run-binding-dir",
        ("run", SHORT, "--binding", "bdir"),
        "bdir: is a directory",
        {"bdir/.keep": ""},
    ),
    Bad("validate-missing", ("validate", "nope.yaml"), "nope.yaml: no such file or directory"),
    Bad("list-missing", ("list", "nope"), "nope: no such file or directory"),
    Bad(
        "firmware-duration-negative",
        ("firmware", "--duration", "-1"),
        "--duration -1.0: expected a number of seconds >= 0",
    ),
    Bad(
        "firmware-duration-nan",
        ("firmware", "--duration", "nan"),
        "--duration nan: expected a number of seconds >= 0",
    ),
    Bad(
        "firmware-duration-inf",
        ("firmware", "--duration", "inf"),
        "--duration inf: expected a number of seconds >= 0",
    ),
    Bad("firmware-duration-text", ("firmware", "--duration", "soon"), "invalid float value"),
    Bad("firmware-external", ("firmware", "--firmware", "external"), "runs on its own"),
    Bad("firmware-faulty", ("firmware", "--firmware", "faulty:x"), "unknown faulty firmware 'x'"),
    Bad(
        "firmware-bus",
        ("firmware", "--bus", "nope:x", "--duration", "0"),
        "unknown interface 'nope'",
    ),
    Bad(
        "firmware-binding-missing",
        ("firmware", "--binding", "nope.yaml", "--duration", "0"),
        "nope.yaml: file not found",
    ),
    Bad("device-missing", ("device", "--device", "nope.yaml"), "nope.yaml"),
    Bad("device-patient-unknown", ("device", "--patient", "nobody"), "shipped patients"),
    Bad("device-patient-typo", ("device", "--patient", "male_p5"), "did you mean"),
    Bad("show-missing", ("show", "nowhere"), "no report here"),
    Bad("show-garbage", ("show", "r"), "cannot read the report", {"r/report.json": "{"}),
    Bad(
        "show-not-a-report",
        ("show", "r"),
        "not a crawl-bench-report file",
        {"r/report.json": "[1, 2]"},
    ),
    Bad(
        "show-unfinished",
        ("show", "r"),
        "the run did not finish",
        {"r/report.json": '{"format": "crawl-bench-report", "finished": false, "scenarios": []}'},
        rc=1,
    ),
    Bad(
        "show-no-verdict",
        ("show", "r"),
        "UNKNOWN x: the report gives no verdict",
        {
            "r/report.json": '{"format": "crawl-bench-report", "finished": true, '
            '"scenarios": [{"name": "x"}]}'
        },
        rc=1,
    ),
    Bad(
        "show-pending",
        ("show", "r"),
        "PENDING x: not run",
        {
            "r/report.json": '{"format": "crawl-bench-report", "finished": false, "scenarios": '
            '[{"name": "x", "passed": false, "ended": "pending"}]}'
        },
        rc=1,
    ),
    Bad(
        "show-bad-ending",
        ("show", "r"),
        "malformed scenario entry",
        {
            "r/report.json": '{"format": "crawl-bench-report", "finished": true, "scenarios": '
            '[{"name": "x", "passed": true, "ended": "great"}]}'
        },
    ),
    Bad(
        "show-stem-escapes",
        ("show", "r"),
        "malformed scenario entry",
        {
            "r/report.json": '{"format": "crawl-bench-report", "finished": true, "scenarios": '
            '[{"name": "x", "passed": true, "ended": "completed", '
            '"files": {"stem": "../../etc/x"}}]}'
        },
    ),
    Bad(
        "verbose-passthrough",
        ("-v", "can-budget", "--bitrate", "0"),
        "0 bit/s is outside 1000 .. 10000000",
    ),
    Bad("fuzz-frames-zero", ("fuzz", "--frames", "0"), "0: expected a number >= 1"),
    Bad("fuzz-modes-unknown", ("fuzz", "--modes", "flying"), "expected a comma-separated list"),
    Bad("fuzz-logs-file", ("fuzz", "--frames", "1", "--logs", "f/x"), "--logs f/x:", {"f": "x"}),
    Bad("perf-unknown", ("perf", "nope"), "invalid choice: 'nope'"),
    Bad("no-command", (), "the following arguments are required: command"),
    Bad("unknown-command", ("fly",), "invalid choice: 'fly'"),
]

# -- can-budget and DBC files ---------------------------------------------------------------
DBCS = [
    Bad("budget-bitrate-zero", ("can-budget", "--bitrate", "0"), "0 bit/s is outside"),
    Bad("budget-bitrate-negative", ("can-budget", "--bitrate", "-1"), "-1 bit/s is outside"),
    Bad("budget-bitrate-text", ("can-budget", "--bitrate", "1M"), "'1M' is not a whole number"),
    Bad("budget-limit-nan", ("can-budget", "--limit", "nan"), "expected a percentage"),
    Bad("budget-limit-zero", ("can-budget", "--limit", "0"), "expected a percentage"),
    Bad("budget-limit-over", ("can-budget", "--limit", "150"), "expected a percentage"),
    Bad("budget-over", ("can-budget", "--limit", "10"), "OVER BUDGET", rc=1),
    Bad("budget-dbc-missing", ("can-budget", "--dbc", "nope.dbc"), "nope.dbc: DBC file not found"),
    Bad(
        "budget-dbc-dir",
        ("can-budget", "--dbc", "ddir"),
        "ddir: DBC file is a directory",
        {"ddir/.keep": ""},
    ),
    dbc_row("budget-dbc-garbage", "garbage\n", "x.dbc: cannot load DBC"),
    dbc_row("budget-dbc-empty", "", "x.dbc:"),
    dbc_row("budget-dbc-binary", b"\x00\xff\xfe" * 100, "x.dbc: cannot load DBC"),
    dbc_row("budget-dbc-truncated", DBC[:3000], "no message has a cycle time"),
    dbc_row("budget-dbc-cut-mid-message", DBC[: DBC.index("BO_ ") + 40], "nothing to budget"),
    dbc_row("budget-dbc-huge", "x" * 1_000_001, "over the limit of 1000000"),
]

# -- scenario files -------------------------------------------------------------------------
NESTED = "name: bad\ndescription: deep\nsteps: " + "[" * 3000 + "]" * 3000 + "\n"
BOMB = "".join(f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9) if i else 'x'}]\n" for i in range(9))
SCENARIOS = [
    validate("yaml-nul-byte", scn() + "x: \x00\n", "s.yaml:10: character #x0000 is not allowed"),
    validate("yaml-nesting", NESTED, "s.yaml:3: nested deeper than 32 levels"),
    validate("yaml-alias-bomb", BOMB, "more than"),
    validate("yaml-alias-cycle", "a: &a [*a]\n", "nested deeper than 32 levels"),
    validate(
        "yaml-too-many-aliases",
        "a: &a 1\nb: [" + ", ".join(["*a"] * 70) + "]\n",
        "more than 64 YAML aliases",
    ),
    validate("yaml-huge-file", "# " + "x" * 1_000_001 + "\n", "over the limit of 1000000 bytes"),
    validate("yaml-not-utf8", b"name: \xff\xfe\n", "s.yaml:1: not UTF-8 text"),
    validate("yaml-tab", "name:\n\tbad\n", "s.yaml:2: malformed YAML"),
    validate("yaml-two-documents", scn() + "---\nname: other\n", "malformed YAML"),
    validate("yaml-bad-date", scn(extra="seed: 2024-13-45"), "malformed YAML: month must be"),
    validate("yaml-merge-key", scn(extra="<<: {seed: 1}"), "merge keys (<<) are not supported"),
    validate("yaml-list-top", "- 1\n- 2\n", "s.yaml:1:"),
    validate("yaml-scalar-top", "hello\n", "s.yaml:1:"),
    validate("name-dot", scn("name: bad", "name: ."), "s.yaml:1: name: name '.' is only dots"),
    validate("name-dots", scn("name: bad", "name: '...'"), "is only dots"),
    validate("name-slash", scn("name: bad", "name: ../x"), "may use only letters"),
    validate(
        "name-long",
        scn("name: bad", "name: " + "a" * 5000),
        "name of 5000 characters is over the limit of 200",
    ),
    validate("name-empty", scn("name: bad", "name: ''"), "s.yaml:1: name:"),
    validate(
        "timeout-huge",
        scn(extra="timeout_s: 1e9"),
        "s.yaml:3: timeout_s: 1e+09 s is over the limit of 600 s",
    ),
    validate("timeout-nan", scn(extra="timeout_s: .nan"), "not a finite number"),
    validate("timeout-inf", scn(extra="timeout_s: .inf"), "not a finite number"),
    validate("timeout-negative", scn(extra="timeout_s: -1"), "must be > 0"),
    validate("timeout-string", scn(extra="timeout_s: soon"), "expected number, got 'soon'"),
    validate(
        "wait-timeout-1e9",
        scn("timeout_s: 60}", "timeout_s: 1e9}"),
        "s.yaml:7: steps[3].wait.timeout_s: timeout_s 1e+09 is longer than",
    ),
    validate("wait-timeout-nan", scn("timeout_s: 60}", "timeout_s: .nan}"), "not a finite number"),
    validate("wait-timeout-inf", scn("timeout_s: 60}", "timeout_s: .inf}"), "not a finite number"),
    validate(
        "wait-for-negative",
        scn('until: "cycles >= 1", timeout_s: 60', "for_s: -1"),
        "steps[3].wait.for_s",
    ),
    validate("wait-cycles-garbage", scn('"cycles >= 1"', '"cycles >= many"'), "s.yaml:7:"),
    validate(
        "speed-nan",
        scn("speed: 1.0", "speed: .nan"),
        "s.yaml:6: steps[2].hmi.speed: not a finite number",
    ),
    validate("speed-inf", scn("speed: 1.0", "speed: .inf"), "steps[2].hmi.speed"),
    validate("speed-negative", scn("speed: 1.0", "speed: -1"), "must be > 0"),
    validate("speed-1e9", scn("speed: 1.0", "speed: 1e9"), "value 1000000000.0 out of range"),
    validate("speed-string", scn("speed: 1.0", "speed: fast"), "expected number, got 'fast'"),
    validate(
        "repetitions-65536", scn("repetitions: 1", "repetitions: 65536"), "steps[2].hmi.repetitions"
    ),
    validate("repetitions-zero", scn("repetitions: 1", "repetitions: 0"), "must be >= 1"),
    validate("repetitions-float", scn("repetitions: 1", "repetitions: 1.5"), "expected integer"),
    validate("mode-unknown", scn("passive_sync", "passive_snyc"), "did you mean 'passive_sync'"),
    validate("command-unknown", scn("command: setup", "command: launch"), "'launch' is not one"),
    validate(
        "tolerance-inf",
        scn("max_deg: 0.1", "max_deg: .inf"),
        "s.yaml:9: checks[0].tracking.max_deg: not a finite number",
    ),
    validate("tolerance-nan", scn("max_deg: 0.1", "max_deg: .nan"), "not a finite number"),
    validate("tolerance-negative", scn("max_deg: 0.1", "max_deg: -1"), "checks[0].tracking"),
    validate("tolerance-huge", scn("max_deg: 0.1", "max_deg: 1e9"), "checks[0].tracking"),
    validate(
        "check-unknown", scn("tracking: {max_deg: 0.1}", "trackin: {}"), "did you mean 'tracking'"
    ),
    validate("seed-negative", scn(extra="seed: -5"), "s.yaml:3: seed: value -5 out of range"),
    validate("seed-huge", scn(extra=f"seed: {2**64}"), "s.yaml:3: seed:"),
    validate("seed-float", scn(extra="seed: 1.5"), "expected integer"),
    validate("bus-unknown", scn(extra="bus: 'nope:x'"), "s.yaml:3: bus: bus spec 'nope:x'"),
    validate(
        "firmware-unknown",
        scn(extra="firmware: 'faulty:nope'"),
        "s.yaml:3: firmware: unknown faulty firmware",
    ),
    validate("clock-unknown", scn(extra="clock: fast"), "s.yaml:3: clock:"),
    validate("patient-unknown", scn(extra="patient: nobody"), "s.yaml:3: patient: unknown"),
    validate("patient-file-missing", scn(extra="patient: nope.yaml"), "patient file not found"),
    validate("device-file-missing", scn(extra="device: nope.yaml"), "device file not found"),
    validate("binding-file-missing", scn(extra="binding: nope.yaml"), "binding file not found"),
    validate(
        "parametrize-million",
        scn(
            extra="parametrize:\n"
            + "".join(f"  p{i}: [{', '.join('0123456789')}]\n" for i in range(6))
        ),
        "10 x 10 x 10 x 10 x 10 x 10 = 1000000 combinations, over the limit of 256",
    ),
    validate(
        "parametrize-ten-thousand",
        scn(
            extra="parametrize:\n"
            + "".join(f"  p{i}: [{', '.join('0123456789')}]\n" for i in range(4))
        ),
        "= 10000 combinations, over the limit of 256",
    ),
    validate("parametrize-empty-list", scn(extra="parametrize: {speed: []}"), "parametrize"),
    validate(
        "param-undefined",
        scn("speed: 1.0", 'speed: "${sped}"', "params: {speed: 1.0}"),
        "undefined parameter '${sped}'; did you mean 'speed'",
    ),
    validate(
        "param-nan",
        scn("speed: 1.0", 'speed: "${speed}"', "params: {speed: .nan}"),
        "not a finite number",
    ),
    validate(
        "param-1e9-is-a-number",
        scn("speed: 1.0", 'speed: "${speed}"', "params: {speed: 1e9}"),
        "value 1000000000.0 out of range",
    ),
    validate(
        "steps-empty",
        scn(extra="").replace(
            SCENARIO[SCENARIO.index("steps:") :], "steps: []\nchecks:\n  - tracking: {}\n"
        ),
        "s.yaml:3: steps",
    ),
    validate("step-not-a-mapping", scn("  - hmi: {command: setup}", "  - hmi"), "s.yaml:4:"),
    validate(
        "step-two-kinds",
        scn("  - hmi: {command: setup}", "  - {hmi: {command: setup}, wait: {for_s: 1}}"),
        "s.yaml:4:",
    ),
    validate(
        "inject-unknown-axis",
        scn(
            '  - wait: {until: "cycles',
            '  - inject: {drive_fault: left.handle_q}\n  - wait: {until: "cycles',
        ),
        "s.yaml:7: steps[3].inject.drive_fault: 'left.handle_q' is not one of",
    ),
    validate(
        "inject-two-events",
        scn(
            '  - wait: {until: "cycles',
            '  - inject: {estop: press, drive_fault: left.handle_x}\n  - wait: {until: "cycles',
        ),
        "s.yaml:7:",
    ),
    validate(
        "final-state-unknown-fault",
        scn("  - tracking: {max_deg: 0.1}", "  - final_state: {state: ready, fault: bogus}"),
        "s.yaml:9:",
    ),
    validate("requires-typo", scn(extra="requires: [rom_limit]"), "s.yaml:3: requires[0]:"),
    validate("key-typo", scn(extra="descripton: x"), "did you mean 'description'"),
]

# -- device and patient files -------------------------------------------------------------
DEVICES = [
    device_row(
        "device-nan",
        dev("lift_default_m: 0.55", "lift_default_m: .nan"),
        "d.yaml:45: machine.bed.lift_default_m: nan is not a finite number",
    ),
    device_row(
        "device-inf-torque", dev("peak_torque_Nm: 2.4", "peak_torque_Nm: .inf"), "d.yaml:91:"
    ),
    device_row(
        "device-default-outside-range",
        dev("lift_default_m: 0.55", "lift_default_m: 0.95"),
        "d.yaml:45: machine.bed.lift_default_m:",
    ),
    device_row(
        "device-range-reversed",
        dev("shoulder: [51, 135]", "shoulder: [135, 51]"),
        "d.yaml:18: kinematics.joint_ranges_deg.shoulder: range min 135 > max 51",
    ),
    device_row(
        "device-range-nan", dev("shoulder: [51, 135]", "shoulder: [.nan, 135]"), "d.yaml:18:"
    ),
    device_row(
        "device-offset-outside-range",
        dev("offsets_deg: [93.0, 60.0, 22.5]", "offsets_deg: [300.0, 60.0, 22.5]"),
        "d.yaml:36: trajectory.offsets_deg:",
    ),
    device_row(
        "device-offset-nan",
        dev("offsets_deg: [93.0, 60.0, 22.5]", "offsets_deg: [.nan, 60.0, 22.5]"),
        "d.yaml:36:",
    ),
    device_row(
        "device-period-zero",
        dev("periods_s: [24.0, 12.0, 12.0]", "periods_s: [0, 12.0, 12.0]"),
        "d.yaml:33:",
    ),
    device_row(
        "device-wave-unknown",
        dev("waves: [-cos, sin, -cos]", "waves: [tan, sin, -cos]"),
        "d.yaml:35:",
    ),
    device_row("device-negative-length", dev("length_m: 2.0", "length_m: -2.0"), "d.yaml:41:"),
    device_row("device-kind-typo", dev("kind: linear", "kind: linaer"), "d.yaml:90:"),
    device_row(
        "device-encoder-zero",
        dev("encoder_counts_per_rev: 131072", "encoder_counts_per_rev: 0"),
        "d.yaml:94:",
    ),
    device_row(
        "device-mass-string",
        dev("frame_mass_kg: 80.0", "frame_mass_kg: heavy"),
        "d.yaml:43: machine.bed.frame_mass_kg: expected number, got 'heavy'",
    ),
    device_row(
        "device-1e9-is-a-number",
        dev("frame_mass_kg: 80.0", "frame_mass_kg: 1e9x"),
        "d.yaml:43: machine.bed.frame_mass_kg: expected number, got '1e9x'",
    ),
    device_row("device-unknown-key", dev("  bed:\n", "  bedd:\n"), "d.yaml:40:"),
    device_row("device-missing-key", dev("    length_m: 2.0\n", ""), "machine.bed"),
    device_row(
        "device-coupling", dev("coupling: contralateral", "coupling: sideways"), "d.yaml:71:"
    ),
    device_row("device-nul", DEVICE + "\x00", "character #x0000 is not allowed"),
    device_row("device-empty", "", "d.yaml:"),
    device_row("device-nesting", "a: " + "[" * 100 + "]" * 100 + "\n", "nested deeper than"),
    patient_row(
        "patient-nan-arm",
        pat("upper_arm_m: 0.313", "upper_arm_m: .nan"),
        "p.yaml:14: upper_arm_m: nan is not a finite number",
    ),
    patient_row("patient-inf-mass", pat("body_mass_kg: 59.0", "body_mass_kg: .inf"), "p.yaml:11:"),
    patient_row(
        "patient-negative-arm",
        pat("upper_arm_m: 0.313", "upper_arm_m: -0.3"),
        "p.yaml:14: upper_arm_m:",
    ),
    patient_row("patient-zero-arm", pat("forearm_m: 0.237", "forearm_m: 0"), "p.yaml:15:"),
    patient_row("patient-huge-arm", pat("upper_arm_m: 0.313", "upper_arm_m: 1e9"), "p.yaml:14:"),
    patient_row(
        "patient-limits-reversed",
        pat("elbow: [0.0, 145.0]", "elbow: [145.0, 0.0]"),
        "p.yaml:32: joint_limits_deg.elbow: range min 145.0 > max 0.0",
    ),
    patient_row("patient-damping-nan", pat("shoulder: 0.75", "shoulder: .nan"), "p.yaml:"),
    patient_row(
        "patient-fraction-over-one",
        pat("mass_fraction: 0.028", "mass_fraction: 2.8"),
        "p.yaml:23: segments.upper_arm.mass_fraction: value 2.8 out of range",
    ),
    patient_row(
        "patient-string-stature",
        pat("stature_m: 1.678", "stature_m: tall"),
        "p.yaml:10: stature_m: expected number, got 'tall'",
    ),
    patient_row("patient-missing-key", pat("hand_m: 0.183\n", ""), "missing key 'hand_m'"),
    patient_row("patient-alias-bomb", BOMB, "more than"),
]

# -- binding files --------------------------------------------------------------------------
BINDINGS = [
    binding_row(
        "binding-two-roles-one-signal",
        binding(
            "left.handle_x.status.velocity: LeftHandleX_Status.Velocity",
            "left.handle_x.status.velocity: LeftHandleX_Status.Position",
        ),
        "b.yaml:19: roles.left.handle_x.status.velocity: 'LeftHandleX_Status.Position' "
        "is already bound to role 'left.handle_x.status.position' (line 18)",
    ),
    binding_row(
        "binding-unknown-role",
        binding("left.handle_x.status.velocity:", "left.handle_x.status.velocty:"),
        "did you mean 'left.handle_x.status.velocity'",
    ),
    binding_row(
        "binding-unknown-message",
        binding("LeftHandleX_Status.Velocity", "LeftHandleX_Statu.Velocity"),
        "unknown message 'LeftHandleX_Statu'",
    ),
    binding_row(
        "binding-unknown-signal",
        binding("LeftHandleX_Status.Velocity", "LeftHandleX_Status.Speed"),
        "message 'LeftHandleX_Status' has no signal 'Speed'",
    ),
    binding_row(
        "binding-not-message-signal",
        binding("LeftHandleX_Status.Velocity", "Velocity"),
        "expected 'Message.Signal', got 'Velocity'",
    ),
    binding_row(
        "binding-crc-bound",
        binding("LeftHandleX_Status.Velocity", "LeftHandleX_Status.CRC"),
        "is the message's E2E CRC",
    ),
    binding_row(
        "binding-required-missing",
        binding("  left.handle_x.status.velocity: LeftHandleX_Status.Velocity\n", ""),
        "required role 'left.handle_x.status.velocity' is not bound",
    ),
    binding_row(
        "binding-dbc-missing",
        binding("dbc: {assets}/trainer.dbc", "dbc: nope.dbc"),
        "b.yaml:10: dbc: DBC file not found",
    ),
    binding_row(
        "binding-dbc-garbage", binding("dbc: {assets}/trainer.dbc", "dbc: g.dbc"), "b.yaml:10: dbc:"
    ),
    binding_row("binding-nul", BINDING + "\x00", "character #x0000 is not allowed"),
    binding_row("binding-not-mapping", "- a\n- b\n", "b.yaml:1:"),
]


def _with_garbage_dbc(rows: list[Bad]) -> list[Bad]:
    out = []
    for r in rows:
        if r.id == "binding-dbc-garbage":
            r = Bad(r.id, r.argv, r.fragment, {**r.files, "g.dbc": "garbage\n"}, r.rc)
        out.append(r)
    return out


ROWS: list[Bad] = [*CLI, *DBCS, *SCENARIOS, *DEVICES, *_with_garbage_dbc(BINDINGS)]


# -- bus frames -------------------------------------------------------------------------------
# Each row: frames sent in order to one bench port; the last one must get the outcome ``kind``
# (a rejection kind of bench.canbus.port.REJECT_KINDS, or "ok") with ``fragment`` in its error.
# tests/cli/test_cli_bad_frames.py sends them.


@dataclass(frozen=True)
class BadFrame:
    id: str
    frames: tuple[tuple[int, bytes, str], ...]  # (id, payload, flags: "x" ext, "r" rtr, "e" err)
    kind: str
    fragment: str = ""


def _state(counter: int = 0, **values: float) -> bytes:
    from bench.canbus.codec import default_codec

    v = {"State": 4, "Mode": 1, "Phase": 0.5, "CycleCount": 2, "FaultCode": 0, **values}
    return default_codec().encode("Controller_State", v, counter)


def _flip(data: bytes, i: int, mask: int = 0x01) -> bytes:
    b = bytearray(data)
    b[i] ^= mask
    return bytes(b)


def _recrc(data: bytes, frame_id: int = 24) -> bytes:
    from bench.canbus.crc import e2e_crc

    b = bytearray(data)
    b[0] = e2e_crc(frame_id, b, 0)
    return bytes(b)


def _frames() -> list[BadFrame]:
    ok0, ok1 = _state(0), _state(1)
    return [
        BadFrame("frame-unknown-id", ((0x7FF, b"\x00" * 8, ""),), "unknown_id"),
        BadFrame("frame-unknown-id-empty", ((0x123, b"", ""),), "unknown_id"),
        BadFrame("frame-extended-id", ((0x18, ok0, "x"),), "unknown_id"),
        BadFrame("frame-remote", ((0x18, b"", "r"),), "remote_frame"),
        BadFrame("frame-error", ((0, b"", "e"),), "error_frame"),
        BadFrame("frame-short", ((0x18, ok0[:7], ""),), "dlc", "DLC 7 but the DBC says 8"),
        BadFrame("frame-empty", ((0x18, b"", ""),), "dlc", "DLC 0 but the DBC says 8"),
        BadFrame("frame-bad-crc", ((0x18, _flip(ok0, 0), ""),), "crc", "Controller_State"),
        BadFrame("frame-payload-flip", ((0x18, _flip(ok0, 5), ""),), "crc", "expected 0x"),
        BadFrame("frame-crc-zero", ((0x18, b"\x00" * 8, ""),), "crc"),
        BadFrame("frame-all-ones", ((0x18, b"\xff" * 8, ""),), "crc"),
        BadFrame(
            "frame-counter-repeated",
            ((0x18, ok0, ""), (0x18, ok0, "")),
            "counter_repeated",
            "counter 0 repeated",
        ),
        BadFrame(
            "frame-counter-skipped",
            ((0x18, ok0, ""), (0x18, _state(5), "")),
            "counter_skipped",
            "counter 5 skipped, expected 1",
        ),
        BadFrame(
            "frame-state-unknown",
            ((0x18, _recrc(_state(0)[:1] + bytes([0xF0]) + _state(0)[2:]), ""),),
            "range",
            "State",
        ),
        BadFrame(
            "frame-mode-out-of-range",
            ((0x18, _recrc(_flip(_state(0, Mode=4), 2, 0x08)), ""),),
            "range",
            "Mode",
        ),
        BadFrame("frame-forged-valid", ((0x18, ok0, ""), (0x18, ok1, "")), "ok"),
        BadFrame("frame-unknown-fault-code", ((0x18, _state(0, FaultCode=243), ""),), "ok"),
        BadFrame(
            "frame-safety-bad-crc",
            ((0x10, bytes([0x00, 0x00, 0x01, 0, 0, 0]), ""),),
            "crc",
            "Safety_Status",
        ),
        BadFrame("frame-hmi-short", ((0x11, b"\x00\x00", ""),), "dlc", "Hmi_SessionCommand"),
        BadFrame(
            "frame-setpoint-long", ((0x20, b"\x00" * 9, ""),), "dlc", "DLC 9 but the DBC says 8"
        ),
    ]


FRAMES: list[BadFrame] = _frames()
